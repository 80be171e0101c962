//! Section 5 as the `grib` crate is handed it: code table 5.1 = 1 (integer
//! original values) read as 0, since the packings decode both alike.

use super::check::SubSections;

/// Section 5 with its type of original field values (code table 5.1,
/// octet 21) set from 1 (integers) to 0 (floating point), when it is 1 and
/// the packing is one whose values decode alike for both (simple, complex,
/// JPEG 2000, PNG and CCSDS packing scale the packed integers the same way;
/// 5.1 only says what the values were before packing); `None` otherwise.
pub(super) fn integer_valued(bytes: &[u8], sections: &SubSections) -> Option<Vec<u8>> {
    let s5 = bytes.get(sections.s5.0..sections.s5.1)?;
    let template = u16::from_be_bytes([*s5.get(9)?, *s5.get(10)?]);
    if *s5.get(20)? != 1 || !matches!(template, 0 | 2 | 3 | 40 | 41 | 42) {
        return None;
    }
    let mut s5 = s5.to_vec();
    s5[20] = 0;
    Some(s5)
}
