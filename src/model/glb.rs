//! The binary glTF container (`.glb`): a 12-byte header, a JSON chunk padded with spaces and
//! an optional BIN chunk padded with zeros, every chunk 4-byte aligned (glTF 2.0 §4.4).

/// Writes a `.glb` around `json` and the concatenation of `bin_parts` (the BIN chunk is left
/// out when the parts are all empty).
pub fn write(json: &[u8], bin_parts: &[&[u8]]) -> Vec<u8> {
    let json_len = json.len().next_multiple_of(4);
    let bin_raw: usize = bin_parts.iter().map(|p| p.len()).sum();
    let bin_len = bin_raw.next_multiple_of(4);
    let total = 12 + 8 + json_len + if bin_raw == 0 { 0 } else { 8 + bin_len };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json_len as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(json);
    out.resize(20 + json_len, b' ');
    if bin_raw > 0 {
        out.extend_from_slice(&(bin_len as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        for p in bin_parts {
            out.extend_from_slice(p);
        }
        out.resize(total, 0);
    }
    out
}
