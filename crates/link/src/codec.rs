//! MAVLink frames to and from bytes, with the `mavlink` crate's decoder.
//!
//! Datagrams are decoded one by one (a truncated frame cannot swallow the
//! next datagram); a TCP stream keeps one decoder whose buffer is fixed in
//! size, so neither path grows with what arrives.

use std::io::{self, Read};
use std::sync::Arc;

use mavlink::dialects::common::MavMessage;
use mavlink::error::MessageReadError;
use mavlink::{MAVLinkMessageRaw, MavHeader, MavlinkReader, Message};

use crate::signing::Signing;

/// Frames out of a piece of input, with what was wrong in it.
#[derive(Debug, Default)]
pub struct Decoded {
    pub frames: Vec<(MavHeader, MavMessage)>,
    /// Frames whose CRC matched but whose content did not decode.
    pub undecodable: u64,
    /// Frames refused by the signing check: signed with another key, a
    /// replayed timestamp, or unsigned where signing is required.
    pub unsigned_refused: u64,
}

/// Decodes every frame in one datagram; with `signing`, only frames that
/// pass its check.
pub fn decode_datagram(data: &[u8], signing: Option<&Signing>, out: &mut Decoded) {
    let mut reader = MavlinkReader::with_capacity(data.len(), data);
    while read_one(&mut reader, signing, out) {}
}

/// Reads the next frame into `out`; false at the end of the input.
fn read_one<R: Read>(reader: &mut MavlinkReader<R>, signing: Option<&Signing>, out: &mut Decoded) -> bool {
    let raw = match reader.read_any_raw_message::<MavMessage>() {
        Ok(raw) => raw,
        Err(MessageReadError::Parse(_)) => {
            out.undecodable += 1;
            return true;
        }
        Err(MessageReadError::Io(_)) => return false,
    };
    if let Some(s) = signing {
        let ok = match &raw {
            MAVLinkMessageRaw::V1(_) => !s.required(),
            MAVLinkMessageRaw::V2(m) => s.data().verify_signature(m),
        };
        if !ok {
            out.unsigned_refused += 1;
            return true;
        }
    }
    match MavMessage::parse(raw.version(), raw.message_id(), raw.payload()) {
        Ok(m) => out.frames.push((
            MavHeader {
                system_id: raw.system_id(),
                component_id: raw.component_id(),
                sequence: raw.sequence(),
            },
            m,
        )),
        Err(_) => out.undecodable += 1,
    }
    true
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
    pub fn push(&mut self, chunk: &[u8], signing: Option<&Signing>, out: &mut Decoded) {
        let feed = self.reader.get_mut();
        feed.buf.clear();
        feed.buf.extend_from_slice(chunk);
        feed.pos = 0;
        while read_one(&mut self.reader, signing, out) {}
    }
}

/// Encodes messages as MAVLink 2 from one system and component, numbering
/// them, signed when the link signs.
#[derive(Debug, Clone)]
pub struct Encoder {
    pub system_id: u8,
    pub component_id: u8,
    seq: u8,
    signing: Option<Arc<Signing>>,
}

impl Encoder {
    pub fn new(system_id: u8, component_id: u8) -> Encoder {
        Encoder {
            system_id,
            component_id,
            seq: 0,
            signing: None,
        }
    }

    /// Signs every frame with `signing`.
    pub fn signed(mut self, signing: Option<Arc<Signing>>) -> Encoder {
        self.signing = signing;
        self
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
        if mavlink::write_v2_msg_signed(&mut buf, header, msg, self.signing.as_deref().map(Signing::data)).is_err() {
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
        decode_datagram(&d, None, &mut out);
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
        decode_datagram(&bad, None, &mut out);
        decode_datagram(&good[..good.len() - 3], None, &mut out);
        assert!(out.frames.is_empty());
        decode_datagram(&good, None, &mut out);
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
                dec.push(piece, None, &mut out);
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

    #[test]
    fn signed_frames_pass_only_with_the_same_key_and_unsigned_ones_only_when_allowed() {
        let key = [7u8; 32];
        let ours = || Some(Arc::new(Signing::new(key, false)));
        let mut signed = Encoder::new(1, 1).signed(ours());
        let mut plain = Encoder::new(1, 1);
        let frame = signed.encode(&hud(3.0));
        // A signed MAVLink 2 frame carries 13 bytes more: link id,
        // timestamp, signature.
        assert_eq!(frame.len(), plain.encode(&hud(3.0)).len() + 13);
        let check = |bytes: &[u8], s: &Signing| {
            let mut out = Decoded::default();
            decode_datagram(bytes, Some(s), &mut out);
            (out.frames.len(), out.unsigned_refused)
        };
        let same = Signing::new(key, false);
        assert_eq!(check(&frame, &same), (1, 0));
        // The same frame again is a replay: its timestamp is not newer.
        assert_eq!(check(&frame, &same), (0, 1));
        assert_eq!(check(&signed.encode(&hud(4.0)), &same), (1, 0));
        assert_eq!(
            check(&signed.encode(&hud(5.0)), &Signing::new([8u8; 32], false)),
            (0, 1)
        );
        let unsigned = plain.encode(&hud(6.0));
        assert_eq!(check(&unsigned, &Signing::new(key, false)), (1, 0));
        assert_eq!(check(&unsigned, &Signing::new(key, true)), (0, 1));
        // Without signing every frame passes, signed or not.
        let mut out = Decoded::default();
        decode_datagram(&signed.encode(&hud(7.0)), None, &mut out);
        assert_eq!(out.frames.len(), 1);
    }
}
