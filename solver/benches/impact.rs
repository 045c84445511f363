//! One impact evaluation (target: ≤ 50 ns).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use nearimpact_solver::{
    club_force, couples_for, impact, impact_kinematics, moment_of_force_n_m, Geometry, Model,
    Swing, SwingParams,
};

fn bench_impact(c: &mut Criterion) {
    let model = Model::paper();
    let swing = Swing::new(SwingParams::default()).unwrap();
    c.bench_function("impact/section_vii_swing", |b| {
        b.iter(|| impact(black_box(&model), black_box(&swing)))
    });
    // The closed-form core without the record: pose, kinematics, couples, force and moment.
    // `impact` adds validation, two `atan2` for the angles and the 33-field record.
    let geometry = Geometry::new(&model, 0.0784).unwrap();
    c.bench_function("impact/core_pose_kinematics_couples_force", |b| {
        b.iter(|| {
            let pose = geometry.pose(black_box(0.5 * geometry.y_max_m())).unwrap();
            let m = impact_kinematics(&model, &geometry, &pose, black_box((44.704, 1.0)));
            let k = couples_for(&model, &pose, &m);
            let f = club_force(&model, &pose, &m);
            let moment = moment_of_force_n_m(&model, (pose.sin_phi, pose.cos_phi), &f);
            (k, f.magnitude_n(), moment)
        })
    });
}

criterion_group!(benches, bench_impact);
criterion_main!(benches);
