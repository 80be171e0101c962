use super::*;

#[test]
fn framing_refuses_text_and_broken_messages() {
    let e = frame_messages("a.txt", b"this mentions GRIB files but is text").unwrap_err();
    assert!(matches!(e, GribError::NotGrib { .. }), "{e}");
    let mut m = b"GRIB\xff\xff\x00\x02".to_vec();
    m.extend_from_slice(&41u64.to_be_bytes());
    m.extend_from_slice(b"\x00\x00\x00\x15\x01");
    m.extend_from_slice(&[0; 16]);
    m.extend_from_slice(b"7777");
    let e = frame_messages("m", &m).unwrap_err().to_string();
    assert!(e.contains("ends after section 1"), "{e}");
    let e = frame_messages("m", &m[..20]).unwrap_err().to_string();
    assert!(e.contains("declares 41 bytes but only 20 remain"), "{e}");
    // A section shorter than its fixed octets (here section 1 of 5).
    let mut short = b"GRIB\xff\xff\x00\x02".to_vec();
    short.extend_from_slice(&25u64.to_be_bytes());
    short.extend_from_slice(b"\x00\x00\x00\x05\x01");
    short.extend_from_slice(b"7777");
    let e = frame_messages("m", &short).unwrap_err().to_string();
    assert!(
        e.ends_with("message 1: section 1 at byte 16 has 5 bytes, fewer than the 21 every section 1 has"),
        "{e}"
    );
    let mut g1 = b"GRIB\x00\x00\x1c\x01".to_vec();
    g1.extend_from_slice(&[0; 20]);
    assert!(matches!(frame_messages("x.grib", &g1), Err(GribError::Edition1 { .. })));
}
