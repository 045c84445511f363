//! The Kubernetes manifests (`deploy/kubernetes`, rendered by `kubectl kustomize`) against the
//! binary they run: its options, routes, limits and shutdown. Skipped, saying so, where
//! kubectl is not installed — unless `NEARIMPACT_KUBECTL_TESTS=require` (as CI sets it), where
//! a missing kubectl fails them.

use std::path::Path;
use std::process::Command;
use std::time::Duration;

use clap::{CommandFactory, Parser};
use nearimpact::{Cli, Config};
use serde::Deserialize;
use serde_json::Value;

/// The peak memory of the largest request the default limits allow, a fit of 4,000,000
/// cells with its error surface, while it computes and its answer is written, bytes
/// (BENCHMARKS.md, "Service under load": 230 MB peak RSS for one, 470 MB for two at once).
const LARGEST_FIT_PEAK_BYTES: u64 = 240_000_000;

/// The process itself, before any request, with room for its buffers, bytes.
const PROCESS_BASE_BYTES: u64 = 16_000_000;

/// Set to `require`, a missing kubectl fails the tests instead of skipping them.
const REQUIRE: &str = "NEARIMPACT_KUBECTL_TESTS";

/// The rendered manifests, one JSON value per object; `None` (with the reason printed) where
/// kubectl is missing.
///
/// # Panics
/// Where kubectl is missing and [`REQUIRE`] is `require`.
fn rendered() -> Option<Vec<Value>> {
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("deploy/kubernetes");
    let output = match Command::new("kubectl").arg("kustomize").arg(&base).output() {
        Ok(output) => output,
        Err(err) => {
            let why =
                format!("kubectl cannot be run ({err}); install kubectl to check the manifests");
            assert!(
                std::env::var(REQUIRE).as_deref() != Ok("require"),
                "{REQUIRE}=require: {why}"
            );
            eprintln!("skipped: {why}");
            return None;
        }
    };
    assert!(
        output.status.success(),
        "kubectl kustomize failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let yaml = String::from_utf8(output.stdout).expect("UTF-8 YAML");
    let objects = serde_norway::Deserializer::from_str(&yaml)
        .map(|document| Value::deserialize(document).expect("a YAML document"))
        .collect();
    Some(objects)
}

/// The one object of `kind`.
fn object<'a>(objects: &'a [Value], kind: &str) -> &'a Value {
    let mut found = objects.iter().filter(|o| o["kind"] == kind);
    let first = found.next().unwrap_or_else(|| panic!("no {kind}"));
    assert!(found.next().is_none(), "more than one {kind}");
    first
}

/// The Deployment's one container.
fn container(objects: &[Value]) -> &Value {
    let containers = object(objects, "Deployment")["spec"]["template"]["spec"]["containers"]
        .as_array()
        .expect("containers");
    assert_eq!(containers.len(), 1, "one container");
    &containers[0]
}

/// The command line the container's `args` and `env` amount to, parsed by the binary's own
/// parser: every `NEARIMPACT_*` variable must be one of its options' and every value valid.
fn container_cli(container: &Value) -> Cli {
    let mut argv = vec!["nearimpact".to_string()];
    let args: Vec<String> = container["args"]
        .as_array()
        .map(|a| {
            a.iter()
                .map(|v| v.as_str().expect("a string arg").to_string())
                .collect()
        })
        .unwrap_or_default();
    argv.extend(args.iter().cloned());
    let command = Cli::command();
    for var in container["env"].as_array().into_iter().flatten() {
        let name = var["name"].as_str().expect("an env name");
        let value = var["value"]
            .as_str()
            .expect("an env value given as a string");
        let arg = command
            .get_arguments()
            .find(|a| a.get_env().is_some_and(|e| e == name))
            .unwrap_or_else(|| panic!("`{name}` is none of the binary's variables"));
        let long = format!("--{}", arg.get_long().expect("a long option"));
        // An option given as an argument takes precedence over its variable, as in clap.
        if !args
            .iter()
            .any(|a| a == &long || a.starts_with(&format!("{long}=")))
        {
            argv.extend([long, value.to_string()]);
        }
    }
    Cli::try_parse_from(&argv).unwrap_or_else(|err| panic!("{argv:?}: {err}"))
}

/// The container port that `port` (a name or a number) designates.
fn container_port(container: &Value, port: &Value) -> u64 {
    if let Some(number) = port.as_u64() {
        return number;
    }
    let name = port.as_str().expect("a port name or number");
    container["ports"]
        .as_array()
        .into_iter()
        .flatten()
        .find(|p| p["name"] == name)
        .and_then(|p| p["containerPort"].as_u64())
        .unwrap_or_else(|| panic!("no container port named `{name}`"))
}

/// A Kubernetes quantity (`2`, `500m`, `1Gi`, `512M`) in its base unit.
fn quantity(value: &Value) -> f64 {
    let text = match value {
        Value::String(s) => s.clone(),
        other => other.to_string(),
    };
    let suffixes: [(&str, f64); 9] = [
        ("Ki", 1024.0),
        ("Mi", 1024.0 * 1024.0),
        ("Gi", 1024.0 * 1024.0 * 1024.0),
        ("k", 1e3),
        ("K", 1e3),
        ("M", 1e6),
        ("G", 1e9),
        ("m", 1e-3),
        ("", 1.0),
    ];
    let (number, scale) = suffixes
        .iter()
        .find_map(|(suffix, scale)| text.strip_suffix(suffix).map(|n| (n, *scale)))
        .expect("a suffix, or none");
    number
        .parse::<f64>()
        .unwrap_or_else(|_| panic!("not a quantity: {text}"))
        * scale
}

/// The paths of the service's routes.
fn routes() -> Vec<String> {
    nearimpact::openapi().paths.paths.keys().cloned().collect()
}

#[test]
fn the_probes_the_port_and_the_scrape_annotations_agree_with_the_binarys_bind_and_routes() {
    let Some(objects) = rendered() else { return };
    let container = container(&objects);
    let config_port = u64::from(container_cli(container).bind.port());
    let routes = routes();

    for (probe, path) in [
        ("startupProbe", "/healthz"),
        ("livenessProbe", "/healthz"),
        ("readinessProbe", "/readyz"),
    ] {
        let get = &container[probe]["httpGet"];
        assert_eq!(get["path"], path, "{probe}");
        assert!(routes.iter().any(|r| r == path), "{path} is not a route");
        assert_eq!(
            container_port(container, &get["port"]),
            config_port,
            "{probe}'s port"
        );
    }

    let service = object(&objects, "Service");
    let target = &service["spec"]["ports"][0]["targetPort"];
    assert_eq!(container_port(container, target), config_port, "Service");

    let annotations =
        &object(&objects, "Deployment")["spec"]["template"]["metadata"]["annotations"];
    assert_eq!(annotations["prometheus.io/scrape"], "true");
    assert_eq!(annotations["prometheus.io/port"], config_port.to_string());
    let metrics = annotations["prometheus.io/path"].as_str().expect("a path");
    assert!(
        routes.iter().any(|r| r == metrics),
        "{metrics} is not a route"
    );
}

#[test]
fn the_termination_grace_period_covers_the_drain_delay_and_the_shutdown_grace() {
    let Some(objects) = rendered() else { return };
    let container = container(&objects);
    let config: Config = container_cli(container).config;
    let pod = &object(&objects, "Deployment")["spec"]["template"]["spec"];
    let termination = Duration::from_secs(
        pod["terminationGracePeriodSeconds"]
            .as_u64()
            .expect("terminationGracePeriodSeconds"),
    );
    assert!(
        termination >= config.drain_delay + config.shutdown_grace,
        "{termination:?} < drain {:?} + grace {:?}",
        config.drain_delay,
        config.shutdown_grace
    );
    // A request admitted just before the listener closes may take the request timeout.
    assert!(config.shutdown_grace >= config.request_timeout);
    // Long enough for endpoints to be removed everywhere: more than the default.
    assert!(config.drain_delay >= Config::default().drain_delay);
    // The binary drains by itself; a preStop sleep would only add to the delay.
    assert!(container["lifecycle"].is_null() || container["lifecycle"]["preStop"].is_null());
}

#[test]
fn the_resources_are_those_the_admission_gate_allows() {
    let Some(objects) = rendered() else { return };
    let container = container(&objects);
    let config = container_cli(container).config;
    let resources = &container["resources"];
    for kind in ["requests", "limits"] {
        let cpu = quantity(&resources[kind]["cpu"]);
        assert_eq!(
            cpu, config.heavy_running as f64,
            "{kind}.cpu = --heavy-running"
        );
    }
    assert_eq!(
        quantity(&resources["requests"]["memory"]),
        quantity(&resources["limits"]["memory"]),
        "memory requested = its limit"
    );
    let heavy = config.heavy_running as u64 * LARGEST_FIT_PEAK_BYTES
        + (config.heavy_running + config.heavy_queue_places()) as u64
            * config.body_limit_bytes as u64
        + PROCESS_BASE_BYTES;
    let limit = quantity(&resources["limits"]["memory"]);
    assert!(
        limit >= heavy as f64,
        "memory limit {limit} < {heavy} the gate admits"
    );
    // The largest fit must be allowed, or the peak above is not the one to plan for.
    assert_eq!(config.max_fit_cells, Config::default().max_fit_cells);
}

#[test]
fn the_rollout_keeps_capacity_and_the_pod_runs_unprivileged_as_the_images_user() {
    let Some(objects) = rendered() else { return };
    let deployment = object(&objects, "Deployment");
    let spec = &deployment["spec"];
    assert!(spec["replicas"].as_u64() >= Some(2));
    assert_eq!(spec["strategy"]["rollingUpdate"]["maxUnavailable"], 0);
    let labels = &spec["template"]["metadata"]["labels"];
    assert_eq!(&spec["selector"]["matchLabels"], labels);

    let hpa = object(&objects, "HorizontalPodAutoscaler");
    assert_eq!(hpa["apiVersion"], "autoscaling/v2");
    assert!(hpa["spec"]["minReplicas"].as_u64() >= Some(2));
    assert_eq!(hpa["spec"]["scaleTargetRef"]["kind"], "Deployment");
    assert_eq!(
        hpa["spec"]["scaleTargetRef"]["name"],
        deployment["metadata"]["name"]
    );
    assert_eq!(hpa["spec"]["metrics"][0]["resource"]["name"], "cpu");
    let pdb = object(&objects, "PodDisruptionBudget");
    assert_eq!(&pdb["spec"]["selector"]["matchLabels"], labels);
    assert_eq!(&object(&objects, "Service")["spec"]["selector"], labels);

    let pod = &spec["template"]["spec"];
    assert_eq!(pod["securityContext"]["runAsNonRoot"], true);
    assert_eq!(
        pod["securityContext"]["seccompProfile"]["type"],
        "RuntimeDefault"
    );
    let context = &container(&objects)["securityContext"];
    assert_eq!(context["allowPrivilegeEscalation"], false);
    assert_eq!(context["readOnlyRootFilesystem"], true);
    assert_eq!(context["capabilities"]["drop"], serde_json::json!(["ALL"]));

    // The user is the one the image creates.
    let dockerfile =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("Dockerfile"))
            .expect("the Dockerfile");
    let uid = dockerfile
        .split("--uid ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|uid| uid.parse::<u64>().ok())
        .expect("the Dockerfile creates a user with --uid");
    assert_eq!(pod["securityContext"]["runAsUser"].as_u64(), Some(uid));
}
