//! Buffer views compressed with meshoptimizer's codecs (EXT_meshopt_compression, and its
//! ratified form KHR_meshopt_compression): the extension object of a view names a range of
//! another buffer holding the encoded bytes, and how they decode:
//!
//! ```text
//!   bufferView.extensions.EXT_meshopt_compression =
//!     { buffer, byteOffset = 0, byteLength,        the encoded bytes
//!       byteStride, count,                         decoded: count × byteStride bytes
//!       mode:   ATTRIBUTES (vertex codec) | TRIANGLES (index codec) | INDICES (sequence codec)
//!       filter: NONE | OCTAHEDRAL | QUATERNION | EXPONENTIAL  (ATTRIBUTES only; KHR adds COLOR) }
//!   buffer.extensions.EXT_meshopt_compression = { fallback: true }
//!     the view's own buffer may then hold no data: only decoders read such a file
//! ```
//!
//! The codecs are meshoptimizer-rs, a port of meshoptimizer with byte-identical output and
//! typed errors for malformed streams. EXT streams use vertex codec version 0 (as the
//! extension specifies); KHR also allows version 1 and the COLOR filter.

use gltf::json::Value;
use meshoptimizer_rs::codec::{self, Filter, Mode};
use meshoptimizer_rs::{Limits, Workspace};
use serde::Deserialize;

use super::error::{LoadError, ViewProblem};
use super::limits::MAX_INPUT_BYTES;

pub(super) const EXT: &str = "EXT_meshopt_compression";
pub(super) const KHR: &str = "KHR_meshopt_compression";

/// The extension object of a compressed buffer view, as the file writes it.
#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct ViewJson {
    buffer: usize,
    #[serde(default)]
    byte_offset: u64,
    byte_length: u64,
    byte_stride: usize,
    count: usize,
    mode: String,
    #[serde(default)]
    filter: Option<String>,
}

/// How decoded vertex data is post-processed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Filtering {
    Codec(Filter),
    /// YCoCg colours (KHR only).
    Color,
}

/// One compressed buffer view, checked: where its encoded bytes are and how they decode.
#[derive(Clone, Debug)]
pub(super) struct Compressed {
    pub extension: &'static str,
    /// The buffer holding the encoded bytes, and their range in it.
    pub buffer: usize,
    pub byte_offset: u64,
    pub byte_length: u64,
    stride: usize,
    count: usize,
    mode: Mode,
    filter: Filtering,
}

/// The meshopt extensions of a document: per buffer view, its compression; per buffer,
/// whether it is a fallback that may hold no data.
#[derive(Clone, Debug, Default)]
pub(super) struct Compression {
    pub views: Vec<Option<Compressed>>,
    pub fallback: Vec<bool>,
}

/// Reads the meshopt extension objects of the raw JSON document (the schema types keep no
/// extensions), checking each view's mode, filter, count and stride.
pub(super) fn compression(document: &Value) -> Result<Compression, LoadError> {
    let items = |key: &str| {
        document
            .get(key)
            .and_then(Value::as_array)
            .map_or(&[][..], Vec::as_slice)
    };
    let views = items("bufferViews")
        .iter()
        .enumerate()
        .map(|(index, view)| {
            extension_of(view)
                .map(|(name, v)| checked(index, view, name, v))
                .transpose()
        })
        .collect::<Result<_, _>>()?;
    let fallback = items("buffers")
        .iter()
        .map(|b| {
            extension_of(b).is_some_and(|(_, v)| v.get("fallback") == Some(&Value::Bool(true)))
        })
        .collect();
    Ok(Compression { views, fallback })
}

/// The meshopt extension object of a buffer or buffer view, and the extension's name.
fn extension_of(item: &Value) -> Option<(&'static str, &Value)> {
    let extensions = item.get("extensions")?;
    [EXT, KHR]
        .into_iter()
        .find_map(|name| extensions.get(name).map(|v| (name, v)))
}

/// The compression of buffer view `index` (`view`, whose `name` extension object is `ext`),
/// once its parameters are checked against each other and against the view.
fn checked(
    index: usize,
    view: &Value,
    extension: &'static str,
    ext: &Value,
) -> Result<Compressed, LoadError> {
    let fail = |detail: String| LoadError::BufferView {
        index,
        reason: ViewProblem::Compressed { extension, detail },
    };
    let json = ViewJson::deserialize(ext).map_err(|e| fail(format!("{e}")))?;
    let mode =
        Mode::parse(&json.mode).map_err(|_| fail(format!("unknown mode '{}'", json.mode)))?;
    let filter = match json.filter.as_deref().unwrap_or("NONE") {
        "COLOR" if extension == KHR => Filtering::Color,
        name => Filtering::Codec(
            Filter::parse(name).map_err(|_| fail(format!("unknown filter '{name}'")))?,
        ),
    };
    let decoded = (json.count as u64).saturating_mul(json.byte_stride as u64);
    if decoded > MAX_INPUT_BYTES as u64 || json.byte_length > MAX_INPUT_BYTES as u64 {
        return Err(LoadError::TooLarge {
            what: format!("compressed bufferView {index}"),
            bytes: decoded.max(json.byte_length),
            limit: MAX_INPUT_BYTES as u64,
        });
    }
    let layout_filter = match filter {
        Filtering::Codec(f) => f,
        Filtering::Color => Filter::None,
    };
    let layout = codec::BufferView::new(mode, layout_filter, json.count, json.byte_stride)
        .map_err(|e| {
            fail(format!(
                "{e}: {} elements of {} bytes cannot be {} with filter {}",
                json.count,
                json.byte_stride,
                json.mode,
                json.filter.as_deref().unwrap_or("NONE")
            ))
        })?;
    let parent_length = view.get("byteLength").and_then(Value::as_u64).unwrap_or(0);
    let parent_stride = view.get("byteStride").and_then(Value::as_u64);
    layout
        .validate_parent(parent_length as usize, parent_stride.map(|s| s as usize))
        .map_err(|_| {
            fail(format!(
                "it decodes to {} elements of {} bytes, but the bufferView has byteLength \
                 {parent_length}{}",
                json.count,
                json.byte_stride,
                parent_stride.map_or(String::new(), |s| format!(" and byteStride {s}"))
            ))
        })?;
    if filter == Filtering::Color && mode != Mode::Attributes
        || filter == Filtering::Color && json.byte_stride != 4 && json.byte_stride != 8
    {
        return Err(fail(
            "the COLOR filter needs ATTRIBUTES of 4 or 8 bytes".to_owned(),
        ));
    }
    Ok(Compressed {
        extension,
        buffer: json.buffer,
        byte_offset: json.byte_offset,
        byte_length: json.byte_length,
        stride: json.byte_stride,
        count: json.count,
        mode,
        filter,
    })
}

impl Compressed {
    /// Bytes of the decoded view.
    pub fn decoded_len(&self) -> usize {
        self.count * self.stride
    }

    /// The view's bytes, decoded from `source` (its encoded range), or why they do not.
    pub fn decode(&self, source: &[u8]) -> Result<Vec<u8>, String> {
        let mut workspace = Workspace::new(Limits::default());
        let ws = &mut workspace;
        let (count, stride) = (self.count, self.stride);
        let decoded = match (self.extension, self.filter) {
            (EXT, Filtering::Codec(filter)) => {
                codec::decode_buffer_view(self.mode, filter, count, stride, source, ws)
            }
            (_, filter) => self.decode_khr(filter, source, ws),
        };
        decoded.map_err(|e| {
            format!(
                "its {} bytes do not decode ({e}): the file is damaged, export it again",
                source.len()
            )
        })
    }

    /// KHR_meshopt_compression: vertex codec version 0 or 1, and the COLOR filter.
    fn decode_khr(
        &self,
        filter: Filtering,
        source: &[u8],
        ws: &mut Workspace,
    ) -> Result<Vec<u8>, meshoptimizer_rs::Error> {
        let (count, stride) = (self.count, self.stride);
        let mut data = match self.mode {
            Mode::Attributes => codec::decode_vertex_buffer(count, stride, source, ws)?,
            Mode::Triangles => codec::decode_index_buffer(count, stride, source, ws)?,
            Mode::Indices => codec::decode_index_sequence(count, stride, source, ws)?,
        };
        match filter {
            Filtering::Codec(Filter::None) => {}
            Filtering::Codec(Filter::Octahedral) => {
                codec::decode_filter_oct(&mut data, count, stride, ws)?;
            }
            Filtering::Codec(Filter::Quaternion) => {
                codec::decode_filter_quat(&mut data, count, stride, ws)?;
            }
            Filtering::Codec(Filter::Exponential) => {
                codec::decode_filter_exp(&mut data, count, stride, ws)?;
            }
            Filtering::Color => codec::decode_filter_color(&mut data, count, stride, ws)?,
        }
        Ok(data)
    }
}
