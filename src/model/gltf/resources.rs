//! Where bytes outside the file come from: `data:` URIs (RFC 2397, base64 or percent-encoded)
//! and the caller's files for relative URIs.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap};
use std::hash::BuildHasher;

use base64::engine::general_purpose::{GeneralPurpose, GeneralPurposeConfig};
use base64::engine::DecodePaddingMode;
use base64::Engine as _;

use super::error::UriError;

/// Files a `.gltf` refers to by relative URI (`.bin` buffers, images), supplied by the caller:
/// in the browser, the files dropped together with the `.gltf`.
///
/// The loader asks for the URI as written, then percent-decoded, then without a leading `./`,
/// then by its file name alone, so a map keyed by file name is enough.
pub trait Resources {
    /// The bytes of the file called `name`, if supplied.
    fn get(&self, name: &str) -> Option<&[u8]>;
}

/// No external files: for `.glb` and self-contained `.gltf`.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoResources;

impl Resources for NoResources {
    fn get(&self, _: &str) -> Option<&[u8]> {
        None
    }
}

impl<S: BuildHasher> Resources for HashMap<String, Vec<u8>, S> {
    fn get(&self, name: &str) -> Option<&[u8]> {
        HashMap::get(self, name).map(Vec::as_slice)
    }
}

impl Resources for BTreeMap<String, Vec<u8>> {
    fn get(&self, name: &str) -> Option<&[u8]> {
        BTreeMap::get(self, name).map(Vec::as_slice)
    }
}

/// Base64 as found in the wild: padding optional, trailing bits tolerated.
const BASE64: GeneralPurpose = GeneralPurpose::new(
    &base64::alphabet::STANDARD,
    GeneralPurposeConfig::new()
        .with_decode_padding_mode(DecodePaddingMode::Indifferent)
        .with_decode_allow_trailing_bits(true),
);

/// The payload of a `data:` URI, `None` for any other URI.
pub(super) fn decode_data_uri(uri: &str) -> Option<Result<Vec<u8>, UriError>> {
    let rest = uri.strip_prefix("data:")?;
    let Some((header, payload)) = rest.split_once(',') else {
        return Some(Err(UriError::NoPayload));
    };
    if header.split(';').any(|p| p.eq_ignore_ascii_case("base64")) {
        let cleaned: Cow<'_, str> = if payload.bytes().any(|b| b.is_ascii_whitespace()) {
            Cow::Owned(
                payload
                    .chars()
                    .filter(|c| !c.is_ascii_whitespace())
                    .collect(),
            )
        } else {
            Cow::Borrowed(payload)
        };
        Some(BASE64.decode(cleaned.as_bytes()).map_err(UriError::Base64))
    } else {
        Some(Ok(percent_decode(payload)))
    }
}

/// `%XX` escapes to bytes (invalid escapes are kept as they are).
fn percent_decode(s: &str) -> Vec<u8> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%' && i + 2 < b.len() {
            if let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2])) {
                out.push((h * 16 + l) as u8);
                i += 3;
                continue;
            }
        }
        out.push(b[i]);
        i += 1;
    }
    out
}

/// Looks a relative URI up in the caller's files: as written, percent-decoded, without a
/// leading `./`, and by its file name alone (pages hand over dropped files by name).
pub(super) fn find_resource<'a>(resources: &'a dyn Resources, uri: &str) -> Option<&'a [u8]> {
    let decoded = String::from_utf8_lossy(&percent_decode(uri)).into_owned();
    let file_name = |s: &str| s.rsplit(['/', '\\']).next().unwrap_or(s).to_owned();
    let candidates = [
        uri.to_owned(),
        decoded.clone(),
        decoded.trim_start_matches("./").to_owned(),
        file_name(&decoded),
        file_name(uri),
    ];
    candidates.iter().find_map(|c| resources.get(c))
}
