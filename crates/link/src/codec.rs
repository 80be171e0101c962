//! MAVLink frames to and from bytes, with the `mavlink` crate's decoder.
//!
//! Datagrams are decoded one by one (a truncated frame cannot swallow the
//! next datagram); a TCP stream keeps one decoder whose buffer is fixed in
//! size, so neither path grows with what arrives.

use std::io::{self, Read};

use mavlink::dialects::common::MavMessage;
use mavlink::error::MessageReadError;
use mavlink::{MavHeader, MavlinkReader};

/// Frames out of a piece of input, with what was wrong in it.
#[derive(Debug, Default)]
pub struct Decoded {
    pub frames: Vec<(MavHeader, MavMessage)>,
    /// Frames whose CRC matched but whose content did not decode.
    pub undecodable: u64,
}

/// Decodes every frame in one datagram.
pub fn decode_datagram(data: &[u8], out: &mut Decoded) {
    let mut reader = MavlinkReader::with_capacity(data.len(), data);
    loop {
        match reader.read_any_message::<MavMessage>() {
            Ok(frame) => out.frames.push(frame),
            Err(MessageReadError::Parse(_)) => out.undecodable += 1,
            Err(MessageReadError::Io(_)) => break,
        }
    }
}

/// Bytes handed to the decoder; reading past them says "would block", which
/// leaves the decoder's partial frame in place for the next chunk.
#[derive(Debug, Default)]
pub struct Feed {
    buf: Vec<u8>,
    pos: usize,
}

impl Read for Feed {
    fn read(&mut self, out: &mut [u8]) -> io::Result<usize> {
        let rest = &self.buf[self.pos..];
        if rest.is_empty() {
            return Err(io::ErrorKind::WouldBlock.into());
        }
        let n = rest.len().min(out.len());
        out[..n].copy_from_slice(&rest[..n]);
        self.pos += n;
        Ok(n)
    }
}

/// A decoder for a byte stream that arrives in arbitrary chunks.
pub struct StreamDecoder {
    reader: MavlinkReader<Feed>,
}

impl Default for StreamDecoder {
    fn default() -> Self {
        StreamDecoder {
            reader: MavlinkReader::with_capacity(4096, Feed::default()),
        }
    }
}

impl StreamDecoder {
    /// Decodes what `chunk` completes; a partial frame waits for the next.
    pub fn push(&mut self, chunk: &[u8], out: &mut Decoded) {
        let feed = self.reader.get_mut();
        feed.buf.clear();
        feed.buf.extend_from_slice(chunk);
        feed.pos = 0;
        loop {
            match self.reader.read_any_message::<MavMessage>() {
                Ok(frame) => out.frames.push(frame),
                Err(MessageReadError::Parse(_)) => out.undecodable += 1,
                Err(MessageReadError::Io(_)) => break,
            }
        }
    }
}

/// Encodes messages as MAVLink 2 from one system and component, numbering them.
#[derive(Debug, Clone)]
pub struct Encoder {
    pub system_id: u8,
    pub component_id: u8,
    seq: u8,
}

impl Encoder {
    pub fn new(system_id: u8, component_id: u8) -> Encoder {
        Encoder {
            system_id,
            component_id,
            seq: 0,
        }
    }

    pub fn encode(&mut self, msg: &MavMessage) -> Vec<u8> {
        let header = MavHeader {
            system_id: self.system_id as u32,
            component_id: self.component_id,
            sequence: self.seq,
        };
        self.seq = self.seq.wrapping_add(1);
        let mut buf = Vec::with_capacity(64);
        // Writing to a Vec cannot fail; a message that does not serialise
        // (none in the common dialect) is simply not sent.
        if mavlink::write_v2_msg(&mut buf, header, msg).is_err() {
            buf.clear();
        }
        buf
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mavlink::dialects::common::{HEARTBEAT_DATA, VFR_HUD_DATA};

    fn hud(alt: f32) -> MavMessage {
        MavMessage::VFR_HUD(VFR_HUD_DATA {
            alt,
            ..VFR_HUD_DATA::default()
        })
    }

    #[test]
    fn datagrams_with_several_frames_and_garbage() {
        let mut e = Encoder::new(1, 1);
        let mut d = e.encode(&MavMessage::HEARTBEAT(HEARTBEAT_DATA::default()));
        d.extend_from_slice(&[0xfd, 0x03, 0xfe, 0x00, 1, 2, 3]);
        d.extend(e.encode(&hud(12.5)));
        let mut out = Decoded::default();
        decode_datagram(&d, &mut out);
        assert_eq!(out.frames.len(), 2);
        assert_eq!(out.frames[1].0.sequence, 1);
        assert!(matches!(out.frames[1].1, MavMessage::VFR_HUD(ref h) if h.alt == 12.5));
    }

    #[test]
    fn bad_crc_and_truncation_yield_nothing() {
        let mut e = Encoder::new(1, 1);
        let good = e.encode(&hud(1.0));
        let mut bad = good.clone();
        let last = bad.len() - 1;
        bad[last] ^= 0x55;
        let mut out = Decoded::default();
        decode_datagram(&bad, &mut out);
        decode_datagram(&good[..good.len() - 3], &mut out);
        assert!(out.frames.is_empty());
        decode_datagram(&good, &mut out);
        assert_eq!(out.frames.len(), 1);
    }

    #[test]
    fn a_stream_split_anywhere_decodes_the_same() {
        let mut e = Encoder::new(3, 1);
        let mut stream = Vec::new();
        for i in 0..20 {
            stream.extend(e.encode(&hud(i as f32)));
            stream.extend_from_slice(&[0xfd, 0xff, 0, 0]); // junk between frames
        }
        // The junk's 0xfd claims a 255-byte payload: the frames after it wait
        // until that much has arrived and the CRC fails; then they are found
        // again. More traffic follows, as it would on a live link.
        for _ in 0..12 {
            stream.extend(e.encode(&hud(100.0)));
        }
        for chunk in [1usize, 2, 7, 13, 64, 1000] {
            let mut dec = StreamDecoder::default();
            let mut out = Decoded::default();
            for piece in stream.chunks(chunk) {
                dec.push(piece, &mut out);
            }
            let alts: Vec<f32> = out
                .frames
                .iter()
                .filter_map(|(_, m)| match m {
                    MavMessage::VFR_HUD(h) if h.alt < 100.0 => Some(h.alt),
                    _ => None,
                })
                .collect();
            assert_eq!(alts, (0..20).map(|i| i as f32).collect::<Vec<_>>(), "chunk {chunk}");
        }
    }
}
