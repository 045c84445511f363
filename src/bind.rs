//! `--bind`: a host (an IP address or a name) and a port. A name is resolved at start by the
//! system's resolver, and the service listens on the first of its addresses that can be bound
//! (`[::]:PORT` serves IPv4 and IPv6 on Linux).

use std::fmt;
use std::io;
use std::net::{IpAddr, SocketAddr, ToSocketAddrs};
use std::str::FromStr;

use tokio::net::TcpListener;

/// `HOST:PORT` as `--bind` takes it: `127.0.0.1:8080`, `[::1]:8080`, `localhost:8080`,
/// `0.0.0.0:8080`.
///
/// # Example
/// ```
/// use nearimpact::bind::BindAddr;
/// let named: BindAddr = "localhost:8080".parse().unwrap();
/// assert_eq!((named.host(), named.port()), ("localhost", 8080));
/// let v6: BindAddr = "[::1]:0".parse().unwrap();
/// assert_eq!(v6.to_string(), "[::1]:0");
/// assert!("localhost".parse::<BindAddr>().is_err());
/// assert!("::1:8080".parse::<BindAddr>().is_err());
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BindAddr {
    host: String,
    port: u16,
}

impl BindAddr {
    /// The host: an IP address (IPv6 without its brackets) or a name.
    pub fn host(&self) -> &str {
        &self.host
    }

    /// The port; 0 asks the system for a free one.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// The socket addresses the host stands for, in the resolver's order; blocking, for the
    /// health check, which runs no runtime.
    ///
    /// # Errors
    /// The resolver's, for a name it cannot resolve.
    pub fn resolve_now(&self) -> io::Result<Vec<SocketAddr>> {
        match self.host.parse::<IpAddr>() {
            Ok(ip) => Ok(vec![SocketAddr::new(ip, self.port)]),
            Err(_) => (self.host.as_str(), self.port)
                .to_socket_addrs()
                .map(Iterator::collect),
        }
    }

    /// A listener on the first address the host stands for that can be bound.
    ///
    /// # Errors
    /// [`ListenError`]: a name that does not resolve, or the error of the last address tried;
    /// an address in use ends the search (another address would split the clients).
    pub async fn listen(&self) -> Result<TcpListener, ListenError> {
        let this = self.clone();
        let resolved = tokio::task::spawn_blocking(move || this.resolve_now())
            .await
            .unwrap_or_else(|err| Err(io::Error::other(err)))
            .map_err(|source| ListenError::Unresolved {
                bind: self.clone(),
                source,
            })?;
        let mut last = None;
        for addr in resolved {
            match TcpListener::bind(addr).await {
                Ok(listener) => return Ok(listener),
                Err(source) => {
                    let in_use = source.kind() == io::ErrorKind::AddrInUse;
                    last = Some(ListenError::Bind { addr, source });
                    if in_use {
                        break;
                    }
                }
            }
        }
        Err(last.unwrap_or_else(|| ListenError::Unresolved {
            bind: self.clone(),
            source: io::Error::new(io::ErrorKind::NotFound, "the name has no address"),
        }))
    }
}

impl FromStr for BindAddr {
    type Err = String;

    fn from_str(text: &str) -> Result<Self, Self::Err> {
        if let Ok(addr) = text.parse::<SocketAddr>() {
            return Ok(BindAddr {
                host: addr.ip().to_string(),
                port: addr.port(),
            });
        }
        let wrong = |why: &str| {
            format!("`{text}` {why}: give HOST:PORT, such as 127.0.0.1:8080, localhost:8080 or [::1]:8080")
        };
        let Some((host, port)) = text.rsplit_once(':') else {
            return Err(wrong("has no port"));
        };
        let port: u16 = port
            .parse()
            .map_err(|_| wrong("does not end in a port from 0 to 65535"))?;
        let host = match host.strip_prefix('[').and_then(|h| h.strip_suffix(']')) {
            Some(v6) if v6.parse::<std::net::Ipv6Addr>().is_ok() => v6,
            Some(_) => return Err(wrong("has brackets around something not an IPv6 address")),
            None if host.contains(':') => {
                return Err(wrong("has an IPv6 address without brackets"))
            }
            None => host,
        };
        let is_name = !host.is_empty()
            && host.len() <= 253
            && host.split('.').all(|label| {
                !label.is_empty()
                    && label
                        .bytes()
                        .all(|b| b.is_ascii_alphanumeric() || b == b'-')
            });
        if !is_name && host.parse::<IpAddr>().is_err() {
            return Err(wrong("has no host name or IP address before the port"));
        }
        Ok(BindAddr {
            host: host.to_string(),
            port,
        })
    }
}

impl fmt::Display for BindAddr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.host.contains(':') {
            write!(f, "[{}]:{}", self.host, self.port)
        } else {
            write!(f, "{}:{}", self.host, self.port)
        }
    }
}

/// Why the service could not listen, in words for the person who started it.
#[derive(Debug, thiserror::Error)]
pub enum ListenError {
    /// The host of `--bind` is a name the resolver does not know.
    #[error(
        "could not listen on {bind}: `{}` does not resolve to an address ({source}); give an IP \
         address, or a name this machine resolves, with --bind HOST:PORT",
        .bind.host()
    )]
    Unresolved {
        /// `--bind` as given.
        bind: BindAddr,
        /// The resolver's error.
        source: io::Error,
    },
    /// The address could not be bound.
    #[error("could not listen on {addr}: {}", advice(.source))]
    Bind {
        /// The address tried (the last, for a name of several).
        addr: SocketAddr,
        /// The system's error.
        source: io::Error,
    },
}

/// What a failed bind means, and what to do about it.
fn advice(err: &io::Error) -> String {
    let change = "give another address with --bind HOST:PORT (or NEARIMPACT_BIND)";
    match err.kind() {
        io::ErrorKind::AddrInUse => format!(
            "the address is already in use (another nearimpact, or another program, listens \
             there); stop it, or {change}"
        ),
        io::ErrorKind::PermissionDenied => {
            format!("permission denied (ports below 1024 need privileges); {change}")
        }
        io::ErrorKind::AddrNotAvailable => format!(
            "this machine has no interface with that address; {change}, such as 127.0.0.1 or \
             0.0.0.0 for every interface"
        ),
        _ => format!("{err}; {change}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn addresses_and_names_parse_and_print_back() {
        for text in [
            "127.0.0.1:8080",
            "0.0.0.0:0",
            "[::1]:8080",
            "[::]:80",
            "localhost:8080",
            "nearimpact-0.svc.local:9",
        ] {
            let bind: BindAddr = text.parse().unwrap();
            assert_eq!(bind.to_string(), text);
        }
        for wrong in [
            "localhost",
            ":8080",
            "localhost:",
            "localhost:70000",
            "::1:8080",
            "[localhost]:80",
            "a b:80",
            "host/x:80",
        ] {
            let err = wrong.parse::<BindAddr>().unwrap_err();
            assert!(err.contains("give HOST:PORT"), "{wrong}: {err}");
        }
    }

    #[tokio::test]
    async fn localhost_resolves_and_binds_and_a_taken_port_says_so() {
        let first = "localhost:0"
            .parse::<BindAddr>()
            .unwrap()
            .listen()
            .await
            .unwrap();
        let taken = first.local_addr().unwrap();
        let again = BindAddr {
            host: taken.ip().to_string(),
            port: taken.port(),
        };
        let err = again.listen().await.unwrap_err();
        let message = err.to_string();
        assert!(
            message.starts_with(&format!(
                "could not listen on {taken}: the address is already in use"
            )),
            "{message}"
        );
        assert!(message.contains("--bind"), "{message}");
    }
}
