//! Link addresses as MAVProxy writes them: `udpin:HOST:PORT` (listen on
//! that address only), `udpout:HOST:PORT` (send to it), `tcp:HOST:PORT`
//! (connect to it).

use std::fmt;
use std::str::FromStr;

/// The accepted forms, for error messages.
pub const FORMS: &str = "udpin:HOST:PORT (listen), udpout:HOST:PORT (send to) or tcp:HOST:PORT (connect)";

/// How the link reaches the vehicle.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Bind HOST:PORT and answer whoever sends MAVLink from the chosen vehicle.
    UdpIn,
    /// Send to HOST:PORT from an ephemeral port that only accepts replies from it.
    UdpOut,
    /// Connect to a TCP server at HOST:PORT (ArduPilot SITL's 5760, say).
    Tcp,
}

/// A parsed `--link` address.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct LinkAddr {
    pub mode: Mode,
    /// Host name or IP address, without IPv6 brackets.
    pub host: String,
    /// Port; 0 only for `udpin` (an ephemeral port, reported in the state).
    pub port: u16,
}

/// A `--link` value that is not one of the accepted forms.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("--link {given:?}: {why}; expected {FORMS}")]
pub struct AddrError {
    pub given: String,
    pub why: String,
}

impl LinkAddr {
    pub fn new(mode: Mode, host: &str, port: u16) -> LinkAddr {
        LinkAddr {
            mode,
            host: host.to_string(),
            port,
        }
    }

    /// `host:port` as the socket functions take it (brackets round IPv6).
    pub fn host_port(&self) -> String {
        if self.host.contains(':') {
            format!("[{}]:{}", self.host, self.port)
        } else {
            format!("{}:{}", self.host, self.port)
        }
    }
}

impl fmt::Display for LinkAddr {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let scheme = match self.mode {
            Mode::UdpIn => "udpin",
            Mode::UdpOut => "udpout",
            Mode::Tcp => "tcp",
        };
        write!(f, "{scheme}:{}", self.host_port())
    }
}

impl FromStr for LinkAddr {
    type Err = AddrError;

    fn from_str(s: &str) -> Result<LinkAddr, AddrError> {
        let err = |why: &str| AddrError {
            given: s.to_string(),
            why: why.to_string(),
        };
        let (scheme, rest) = s.split_once(':').ok_or_else(|| err("no scheme"))?;
        let mode = match scheme.to_ascii_lowercase().as_str() {
            "udpin" => Mode::UdpIn,
            "udpout" | "udp" => Mode::UdpOut,
            "tcp" => Mode::Tcp,
            "tcpin" => return Err(err("tcpin (a TCP server) is not supported")),
            _ => return Err(err(&format!("unknown scheme {scheme:?}"))),
        };
        let (host, port) = if let Some(v6) = rest.strip_prefix('[') {
            let (host, after) = v6
                .split_once(']')
                .ok_or_else(|| err("an IPv6 host needs a closing ]"))?;
            let port = after.strip_prefix(':').ok_or_else(|| err("no port after the host"))?;
            (host, port)
        } else {
            rest.rsplit_once(':').ok_or_else(|| err("no port after the host"))?
        };
        if host.is_empty() {
            return Err(err("no host (write 127.0.0.1 or 0.0.0.0 explicitly)"));
        }
        if host.contains(|c: char| c.is_whitespace() || c == '/' || c == '[' || c == ']') {
            return Err(err(&format!("{host:?} is not a host name or address")));
        }
        if host.contains(':') && !rest.starts_with('[') {
            return Err(err("write an IPv6 host in brackets, [::1]"));
        }
        let port: u16 = port
            .parse()
            .map_err(|_| err(&format!("port {port:?} is not a number 0-65535")))?;
        if port == 0 && mode != Mode::UdpIn {
            return Err(err("port 0 is only meaningful for udpin"));
        }
        Ok(LinkAddr {
            mode,
            host: host.to_string(),
            port,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_three_forms() {
        let a: LinkAddr = "udpin:0.0.0.0:14550".parse().unwrap();
        assert_eq!(a, LinkAddr::new(Mode::UdpIn, "0.0.0.0", 14550));
        let a: LinkAddr = "udpout:127.0.0.1:14550".parse().unwrap();
        assert_eq!(a, LinkAddr::new(Mode::UdpOut, "127.0.0.1", 14550));
        let a: LinkAddr = "tcp:localhost:5760".parse().unwrap();
        assert_eq!(a, LinkAddr::new(Mode::Tcp, "localhost", 5760));
        let a: LinkAddr = "udpin:[::1]:14550".parse().unwrap();
        assert_eq!(a, LinkAddr::new(Mode::UdpIn, "::1", 14550));
        assert_eq!(a.to_string(), "udpin:[::1]:14550");
        assert_eq!(a.host_port(), "[::1]:14550");
        // MAVProxy's plain `udp:` is its udpout.
        let a: LinkAddr = "udp:10.0.0.2:14550".parse().unwrap();
        assert_eq!(a.mode, Mode::UdpOut);
    }

    #[test]
    fn errors_are_one_line_and_name_the_forms() {
        for bad in [
            "",
            "14550",
            "serial:/dev/ttyUSB0:57600",
            "udpin:14550",
            "udpin::14550",
            "udpout:127.0.0.1:port",
            "udpout:127.0.0.1:70000",
            "tcp:127.0.0.1:0",
            "tcpin:0.0.0.0:5760",
            "udpin:::1:14550",
            "udpin:[::1:14550",
            "udpin:a b:1",
        ] {
            let e = bad.parse::<LinkAddr>().unwrap_err().to_string();
            assert!(!e.contains('\n'), "{e}");
            assert!(e.contains("udpin:HOST:PORT") && e.contains("tcp:HOST:PORT"), "{e}");
            assert!(e.starts_with("--link "), "{e}");
        }
        let e = "udpout:127.0.0.1:port".parse::<LinkAddr>().unwrap_err().to_string();
        assert!(e.contains("port \"port\" is not a number"), "{e}");
    }
}
