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
/// The loader asks for the file the URI names (percent-decoded, dot segments resolved: see
/// [`external_uris`](super::external_uris), which lists them), then for the URI as written,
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

/// The file a relative URI reference names (RFC 3986 §4.2), as the loader asks the caller's
/// [`Resources`] for it: the path without its `?query` and `#fragment`, percent-decoded
/// (UTF-8), its `.` segments dropped and each `..` folded into the folder before it
/// (`./textures/../a%20b.png` → `a b.png`; a leading `..` stays). `None` for a `data:` URI
/// or any other URI with a scheme (`http:`), which name no file beside the `.gltf`.
pub(super) fn resource_name(uri: &str) -> Option<String> {
    if has_scheme(uri) {
        return None;
    }
    let path = uri.split(['?', '#']).next().unwrap_or(uri);
    let decoded = String::from_utf8_lossy(&percent_decode(path)).into_owned();
    let mut segments: Vec<&str> = Vec::new();
    for segment in decoded.split('/') {
        match segment {
            "" | "." => {}
            ".." if segments.last().is_some_and(|s| *s != "..") => {
                segments.pop();
            }
            s => segments.push(s),
        }
    }
    let joined = segments.join("/");
    Some(if decoded.starts_with('/') {
        format!("/{joined}")
    } else {
        joined
    })
}

/// Whether `uri` starts with a scheme (RFC 3986 §3.1: a letter, then letters, digits, `+`,
/// `-` or `.`, then `:`). A one-letter scheme is taken for a Windows drive (`C:\a.bin`).
fn has_scheme(uri: &str) -> bool {
    let Some((scheme, _)) = uri.split_once(':') else {
        return false;
    };
    scheme.len() > 1
        && scheme.starts_with(|c: char| c.is_ascii_alphabetic())
        && scheme
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '+' | '-' | '.'))
}

/// Looks a relative URI up in the caller's files: by its [`resource_name`], as written, and
/// by its file name alone (pages hand over dropped files by name).
pub(super) fn find_resource<'a>(resources: &'a dyn Resources, uri: &str) -> Option<&'a [u8]> {
    let name = resource_name(uri)?;
    let file_name = |s: &str| s.rsplit(['/', '\\']).next().unwrap_or(s).to_owned();
    let candidates = [
        name.clone(),
        uri.to_owned(),
        file_name(&name),
        file_name(uri),
    ];
    candidates.iter().find_map(|c| resources.get(c))
}
