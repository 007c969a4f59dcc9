//! The outer layers of a file: the `.glb` container (glTF 2.0 §4.4: a 12-byte header, then
//! chunks of `length`, `type` and data, the first one JSON, an optional second one BIN) or
//! plain `.gltf` JSON text, then the JSON document itself.
//!
//! Every chunk length is checked against the file before it is sliced, so a damaged
//! container gives an error and never a panic.

use gltf::json::{Root, Value};

use super::error::LoadError;
use super::meshopt::{compression, Compression};

/// Extensions that change how geometry is stored or placed, which this loader cannot decode
/// (a file requires them only when it cannot be shown without).
const UNDECODABLE: &[(&str, &str)] = &[
    ("KHR_draco_mesh_compression", "Draco mesh compression"),
    ("EXT_mesh_gpu_instancing", "GPU instancing"),
];

/// Extensions the loader decodes or applies, which a file may require without a warning.
const DECODED: &[&str] = &[
    "KHR_mesh_quantization",
    "EXT_meshopt_compression",
    "KHR_meshopt_compression",
    "KHR_texture_transform",
];

/// Extensions that store images in formats other than PNG and JPEG.
const IMAGE_FORMATS: &[&str] = &[
    "KHR_texture_basisu",
    "EXT_texture_webp",
    "EXT_texture_avif",
    "MSFT_texture_dds",
];

const GLB_MAGIC: &[u8; 4] = b"glTF";
const CHUNK_JSON: u32 = 0x4E4F_534A;
const CHUNK_BIN: u32 = 0x004E_4942;

/// The JSON text and the binary chunk (GLB only) of a file.
pub(super) struct Container<'a> {
    pub json: &'a [u8],
    pub bin: Option<&'a [u8]>,
}

/// Splits a `.glb` into its chunks, or passes `.gltf` JSON text through.
pub(super) fn split_container(bytes: &[u8]) -> Result<Container<'_>, LoadError> {
    if bytes.starts_with(GLB_MAGIC) {
        return split_glb(bytes);
    }
    let text = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    match text.iter().find(|b| !b.is_ascii_whitespace()) {
        Some(b'{') => Ok(Container {
            json: text,
            bin: None,
        }),
        Some(_) => Err(LoadError::NotGltf(
            "not a glTF file: a .glb starts with the bytes 'glTF' and a .gltf is JSON text \
             starting with '{'; export the model as glTF 2.0 (.glb or .gltf)"
                .to_owned(),
        )),
        None => Err(LoadError::NotGltf("the file is empty".to_owned())),
    }
}

fn u32_at(bytes: &[u8], at: usize) -> Option<u32> {
    let b = bytes.get(at..at.checked_add(4)?)?;
    Some(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
}

fn split_glb(bytes: &[u8]) -> Result<Container<'_>, LoadError> {
    let truncated = |detail: String| {
        LoadError::NotGltf(format!(
            "the .glb file is truncated or damaged ({detail}): download or export it again"
        ))
    };
    if bytes.len() < 12 {
        return Err(truncated(format!(
            "{} bytes, less than its 12-byte header",
            bytes.len()
        )));
    }
    let version = u32_at(bytes, 4).unwrap_or(0);
    if version != 2 {
        return Err(LoadError::NotGltf(format!(
            "this .glb is glTF version {version}; only glTF 2.0 is supported: re-export or \
             convert the model to glTF 2.0"
        )));
    }
    let total = u32_at(bytes, 8).unwrap_or(0) as usize;
    if total > bytes.len() {
        return Err(truncated(format!(
            "its header says {total} bytes but only {} are present",
            bytes.len()
        )));
    }
    if total < 20 {
        return Err(truncated(format!(
            "its header gives a length of {total} bytes"
        )));
    }
    let data = &bytes[..total];
    let mut at = 12usize;
    let mut json = None;
    let mut bin = None;
    while at < total {
        let (Some(len), Some(kind)) = (u32_at(data, at), u32_at(data, at + 4)) else {
            return Err(truncated(format!("a chunk header at byte {at} is cut off")));
        };
        let start = at + 8;
        let end = start as u64 + u64::from(len);
        if end > total as u64 {
            return Err(truncated(format!(
                "a chunk of {len} bytes at byte {at} runs past the end of the file"
            )));
        }
        let chunk = &data[start..end as usize];
        match kind {
            CHUNK_JSON if json.is_none() && at == 12 => json = Some(chunk),
            CHUNK_BIN if bin.is_none() && json.is_some() => bin = Some(chunk),
            _ => {} // Unknown chunks must be ignored (spec §4.4.3.3).
        }
        // Chunks are 4-byte aligned; a writer that forgot the padding is tolerated.
        at = end as usize;
    }
    let json = json.ok_or_else(|| truncated("its first chunk is not JSON".to_owned()))?;
    Ok(Container { json, bin })
}

/// JSON text → a JSON object, before any schema is applied.
pub(super) fn parse_value(json: &[u8]) -> Result<Value, LoadError> {
    let value: Value = gltf::json::deserialize::from_slice(json).map_err(|e| {
        LoadError::Json(format!(
            "{e} (the file may be truncated or not glTF); export it again"
        ))
    })?;
    if !value.is_object() {
        return Err(LoadError::Json(
            "the top level is not a JSON object".to_owned(),
        ));
    }
    Ok(value)
}

/// JSON text → document, with the checks that must come before the schema is applied, and
/// the meshopt extensions, which the schema types do not keep.
pub(super) fn parse_document(
    json: &[u8],
    warnings: &mut Vec<String>,
) -> Result<(Root, Compression), LoadError> {
    let value = parse_value(json)?;
    check_version(&value)?;
    check_required_extensions(&value, warnings)?;
    into_root(value)
}

/// The document of `json` whatever extensions it requires: for reading its buffers only.
pub(super) fn parse_any_document(json: &[u8]) -> Result<(Root, Compression), LoadError> {
    let value = parse_value(json)?;
    check_version(&value)?;
    into_root(value)
}

fn into_root(mut value: Value) -> Result<(Root, Compression), LoadError> {
    let compression = compression(&value)?;
    // A texture whose only image comes from an extension (KTX2, WebP) has no `source`, which
    // the schema types require: point it at no image, so it is reported and skipped.
    if let Some(textures) = value.get_mut("textures").and_then(Value::as_array_mut) {
        for t in textures.iter_mut().filter_map(Value::as_object_mut) {
            t.entry("source").or_insert(Value::from(u32::MAX));
        }
    }
    let root = gltf::json::deserialize::from_value(value)
        .map_err(|e| LoadError::Json(format!("not a valid glTF 2.0 document: {e}")))?;
    Ok((root, compression))
}

/// Refuses glTF 1.0 and earlier drafts, whose JSON has another structure.
fn check_version(document: &Value) -> Result<(), LoadError> {
    let version = document
        .get("asset")
        .and_then(|a| a.get("version"))
        .and_then(Value::as_str)
        .unwrap_or("");
    if version.starts_with('1') || version.starts_with("0.") {
        return Err(LoadError::NotGltf(format!(
            "this is glTF {version}; only glTF 2.0 is supported: convert or re-export the model \
             as glTF 2.0"
        )));
    }
    Ok(())
}

/// Refuses the required geometry encodings the loader cannot decode, naming all of them;
/// any other required extension is ignored with a warning. KHR_mesh_quantization needs
/// nothing more than the accessor types it allows, which are read; the meshopt extensions
/// are decoded where buffer views use them.
fn check_required_extensions(
    document: &Value,
    warnings: &mut Vec<String>,
) -> Result<(), LoadError> {
    let Some(required) = document.get("extensionsRequired").and_then(Value::as_array) else {
        return Ok(());
    };
    let (mut names, mut features) = (Vec::new(), Vec::new());
    for name in required.iter().filter_map(Value::as_str) {
        if DECODED.contains(&name) {
            continue;
        }
        if let Some(&(_, feature)) = UNDECODABLE.iter().find(|(n, _)| *n == name) {
            if !names.iter().any(|n| n == name) {
                names.push(name.to_owned());
            }
            if !features.iter().any(|f| f == feature) {
                features.push(feature.to_owned());
            }
        } else if IMAGE_FORMATS.contains(&name) {
            warnings.push(format!(
                "textures stored with {name} are not supported (PNG and JPEG are); \
                 materials use their base colour"
            ));
        } else {
            warnings.push(format!(
                "the file requires the extension {name}, which is not supported and was \
                 ignored: the model may look different"
            ));
        }
    }
    if names.is_empty() {
        Ok(())
    } else {
        Err(LoadError::UnsupportedExtension { names, features })
    }
}
