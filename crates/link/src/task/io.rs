//! The link task's transport: the socket (UDP, TCP) or memory channel the
//! task reads and writes, opened and read without awaiting the peer.

use super::*;

/// Where the bytes go: a socket address, or a pair of channels (tests).
pub struct Transport(pub(crate) Kind);

pub(crate) enum Kind {
    Addr(LinkAddr),
    Memory {
        rx: mpsc::Receiver<Vec<u8>>,
        tx: mpsc::Sender<Vec<u8>>,
    },
}

impl Transport {
    pub fn addr(addr: LinkAddr) -> Transport {
        Transport(Kind::Addr(addr))
    }
}

/// The far end of a [`memory_transport`]: each `Vec` is one datagram.
pub struct MemoryPeer {
    pub to_link: mpsc::Sender<Vec<u8>>,
    pub from_link: mpsc::Receiver<Vec<u8>>,
}

/// A transport over channels, for tests on tokio's paused clock. What the
/// link sends beyond `capacity` unread datagrams is dropped, as UDP would.
pub fn memory_transport(capacity: usize) -> (Transport, MemoryPeer) {
    let (to_link, rx) = mpsc::channel(capacity.max(1));
    let (tx, from_link) = mpsc::channel(capacity.max(1));
    (Transport(Kind::Memory { rx, tx }), MemoryPeer { to_link, from_link })
}

pub(super) type Connecting = Pin<Box<dyn Future<Output = std::io::Result<TcpStream>> + Send>>;

pub(crate) enum Io {
    Udp {
        sock: UdpSocket,
        /// Where to send; fixed (and the socket connected) for udpout.
        peer: Option<SocketAddr>,
        connected: bool,
    },
    Tcp {
        target: String,
        read: Option<OwnedReadHalf>,
        write: Option<mpsc::Sender<Vec<u8>>>,
        decoder: StreamDecoder,
    },
    Memory {
        rx: mpsc::Receiver<Vec<u8>>,
        tx: mpsc::Sender<Vec<u8>>,
    },
}

pub(super) enum Incoming {
    Datagram(usize, Option<SocketAddr>),
    Chunk(usize),
    Closed(String),
    /// A socket error that does not end the link (an ICMP refusal on UDP).
    Transient(String),
}

/// Binds or resolves what `transport` names, so that a bad address fails
/// before the link reports itself started.
pub(crate) async fn open(transport: Transport) -> Result<(Io, LinkState), LinkError> {
    let mut state = LinkState::default();
    match transport.0 {
        Kind::Memory { rx, tx } => {
            state.addr = "memory".into();
            Ok((Io::Memory { rx, tx }, state))
        }
        Kind::Addr(addr) => {
            state.addr = addr.to_string();
            let err = |what: &str, e: std::io::Error| LinkError {
                addr: addr.to_string(),
                why: format!("{what}: {e}"),
            };
            let target = addr.host_port();
            let resolved: Vec<SocketAddr> = tokio::net::lookup_host(target.as_str())
                .await
                .map_err(|e| err("cannot resolve the host", e))?
                .collect();
            let first = *resolved.first().ok_or_else(|| LinkError {
                addr: addr.to_string(),
                why: "the host has no address".into(),
            })?;
            match addr.mode {
                Mode::UdpIn => {
                    let sock = UdpSocket::bind(first)
                        .await
                        .map_err(|e| err("cannot listen there", e))?;
                    state.local_addr = sock.local_addr().ok();
                    Ok((
                        Io::Udp {
                            sock,
                            peer: None,
                            connected: false,
                        },
                        state,
                    ))
                }
                Mode::UdpOut => {
                    // An ephemeral port on the interface that reaches the
                    // target, connected to it: replies from anyone else are
                    // dropped by the kernel.
                    let local: SocketAddr = if first.ip().is_loopback() {
                        if first.is_ipv4() {
                            "127.0.0.1:0".parse().unwrap_or(first)
                        } else {
                            "[::1]:0".parse().unwrap_or(first)
                        }
                    } else if first.is_ipv4() {
                        "0.0.0.0:0".parse().unwrap_or(first)
                    } else {
                        "[::]:0".parse().unwrap_or(first)
                    };
                    let sock = UdpSocket::bind(local)
                        .await
                        .map_err(|e| err("cannot open a UDP socket", e))?;
                    sock.connect(first).await.map_err(|e| err("cannot send there", e))?;
                    state.local_addr = sock.local_addr().ok();
                    state.peer = Some(first);
                    Ok((
                        Io::Udp {
                            sock,
                            peer: Some(first),
                            connected: true,
                        },
                        state,
                    ))
                }
                Mode::Tcp => Ok((
                    Io::Tcp {
                        target,
                        read: None,
                        write: None,
                        decoder: StreamDecoder::default(),
                    },
                    state,
                )),
            }
        }
    }
}

impl Io {
    /// Sends one encoded message without waiting; false when it was dropped.
    pub(super) fn send(&mut self, bytes: Vec<u8>) -> bool {
        if bytes.is_empty() {
            return false;
        }
        match self {
            Io::Udp { sock, peer, connected } => match (connected, peer) {
                (true, _) => sock.try_send(&bytes).is_ok(),
                (false, Some(p)) => sock.try_send_to(&bytes, *p).is_ok(),
                (false, None) => false,
            },
            Io::Tcp { write, .. } => write.as_ref().is_some_and(|w| w.try_send(bytes).is_ok()),
            Io::Memory { tx, .. } => tx.try_send(bytes).is_ok(),
        }
    }

    pub(super) fn can_send(&self) -> bool {
        match self {
            Io::Udp { peer, .. } => peer.is_some(),
            Io::Tcp { write, .. } => write.is_some(),
            Io::Memory { .. } => true,
        }
    }

    pub(super) async fn recv(&mut self, buf: &mut [u8]) -> Incoming {
        match self {
            Io::Udp { sock, .. } => match sock.recv_from(buf).await {
                Ok((n, from)) => Incoming::Datagram(n, Some(from)),
                Err(e) => Incoming::Transient(e.to_string()),
            },
            Io::Tcp { read: Some(r), .. } => match r.read(buf).await {
                Ok(0) => Incoming::Closed("the vehicle closed the TCP connection".into()),
                Ok(n) => Incoming::Chunk(n),
                Err(e) => Incoming::Closed(format!("TCP: {e}")),
            },
            Io::Tcp { read: None, .. } => std::future::pending().await,
            Io::Memory { rx, .. } => match rx.recv().await {
                Some(d) => {
                    let n = d.len().min(buf.len());
                    buf[..n].copy_from_slice(&d[..n]);
                    Incoming::Datagram(n, None)
                }
                None => Incoming::Closed("the memory peer went away".into()),
            },
        }
    }
}

pub(super) async fn maybe<F: Future + Unpin>(f: Option<&mut F>) -> F::Output {
    match f {
        Some(f) => f.await,
        None => std::future::pending().await,
    }
}
