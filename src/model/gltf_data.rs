//! The byte layer of the glTF loader: the `.glb` container, buffers (binary chunk, `data:`
//! URIs, caller-supplied files) and accessor decoding.
//!
//! Every offset and length from the file is checked (in `u64`, so sums cannot wrap) before a
//! byte is read, so a hostile file gives an error and never a panic or a huge allocation. The
//! accessor layout follows the glTF 2.0 specification §3.6:
//!
//! ```text
//!   element k of an accessor starts at  view.byteOffset + accessor.byteOffset + k · stride
//!   stride = view.byteStride, or the element size when the view has none
//!   normalised integers: u8 / 255, u16 / 65535, max(i8 / 127, −1), max(i16 / 32767, −1)
//! ```

use std::borrow::Cow;

use base64::engine::general_purpose::{GeneralPurpose, GeneralPurposeConfig};
use base64::engine::DecodePaddingMode;
use base64::Engine as _;
use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;
use gltf::json::Root;

use super::gltf_load::{LoadError, Resources, MAX_ACCESSOR_ELEMENTS, MAX_INPUT_BYTES};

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

/// Base64 as found in the wild: padding optional, trailing bits tolerated.
const BASE64: GeneralPurpose = GeneralPurpose::new(
    &base64::alphabet::STANDARD,
    GeneralPurposeConfig::new()
        .with_decode_padding_mode(DecodePaddingMode::Indifferent)
        .with_decode_allow_trailing_bits(true),
);

/// The payload and declared media type of a `data:` URI, `None` for any other URI.
pub(super) fn decode_data_uri(uri: &str) -> Option<Result<(Vec<u8>, String), String>> {
    let rest = uri.strip_prefix("data:")?;
    let Some((header, payload)) = rest.split_once(',') else {
        return Some(Err(
            "a data: URI without a ',' before its payload".to_owned()
        ));
    };
    let mime = header.split(';').next().unwrap_or("").to_owned();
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
        Some(
            BASE64
                .decode(cleaned.as_bytes())
                .map(|b| (b, mime))
                .map_err(|e| format!("a data: URI that is not valid base64 ({e})")),
        )
    } else {
        Some(Ok((percent_decode(payload), mime)))
    }
}

/// `%XX` escapes to bytes (invalid escapes are kept as they are).
pub(super) fn percent_decode(s: &str) -> Vec<u8> {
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

/// A decoded accessor: `count` elements of `dims` floats each, flattened.
pub(super) struct Floats {
    pub dims: usize,
    pub values: Vec<f32>,
}

/// The file's buffers, loaded on first use.
pub(super) struct Buffers<'a> {
    bin: Option<&'a [u8]>,
    resources: &'a dyn Resources,
    loaded: Vec<Option<Cow<'a, [u8]>>>,
}

impl<'a> Buffers<'a> {
    pub fn new(root: &Root, bin: Option<&'a [u8]>, resources: &'a dyn Resources) -> Self {
        Self {
            bin,
            resources,
            loaded: vec![None; root.buffers.len()],
        }
    }

    /// The bytes of buffer `index`, cut to its declared `byteLength`.
    pub fn get(&mut self, root: &Root, index: usize) -> Result<&[u8], LoadError> {
        let Some(buffer) = root.buffers.get(index) else {
            return Err(LoadError::Invalid(format!(
                "a bufferView refers to buffer {index}, but the file has {} buffers",
                root.buffers.len()
            )));
        };
        if self.loaded[index].is_none() {
            let data: Cow<'a, [u8]> = match buffer.uri.as_deref() {
                None => Cow::Borrowed(self.bin.ok_or_else(|| {
                    LoadError::Invalid(format!(
                        "buffer {index} has no uri, so it must be the binary chunk of a .glb, \
                         and this file has none"
                    ))
                })?),
                Some(uri) => match decode_data_uri(uri) {
                    Some(Ok((bytes, _))) => Cow::Owned(bytes),
                    Some(Err(e)) => {
                        return Err(LoadError::Invalid(format!("buffer {index} has {e}")));
                    }
                    None => Cow::Borrowed(find_resource(self.resources, uri).ok_or_else(|| {
                        LoadError::MissingResource {
                            what: format!("buffer {index}"),
                            uri: uri.to_owned(),
                        }
                    })?),
                },
            };
            if data.len() > MAX_INPUT_BYTES {
                return Err(LoadError::TooLarge {
                    what: format!("buffer {index}"),
                    bytes: data.len() as u64,
                    limit: MAX_INPUT_BYTES as u64,
                });
            }
            let declared = buffer.byte_length.0;
            if (data.len() as u64) < declared {
                return Err(LoadError::Invalid(format!(
                    "buffer {index} declares {declared} bytes but holds only {} (truncated or \
                     wrong file?)",
                    data.len()
                )));
            }
            let data = match data {
                Cow::Borrowed(b) => Cow::Borrowed(&b[..declared as usize]),
                Cow::Owned(mut v) => {
                    v.truncate(declared as usize);
                    Cow::Owned(v)
                }
            };
            self.loaded[index] = Some(data);
        }
        Ok(self.loaded[index].as_deref().unwrap_or(&[]))
    }

    /// The bytes of buffer view `index`, bounds-checked against its buffer.
    pub fn view(&mut self, root: &Root, index: usize) -> Result<&[u8], LoadError> {
        let Some(view) = root.buffer_views.get(index) else {
            return Err(LoadError::Invalid(format!(
                "bufferView {index} does not exist (the file has {})",
                root.buffer_views.len()
            )));
        };
        let buffer_index = view.buffer.value();
        let data = self.get(root, buffer_index)?;
        let start = view.byte_offset.map_or(0, |o| o.0);
        let end = start.saturating_add(view.byte_length.0);
        if end > data.len() as u64 {
            return Err(LoadError::Invalid(format!(
                "bufferView {index} covers bytes {start}..{end} of buffer {buffer_index}, which \
                 has only {} bytes",
                data.len()
            )));
        }
        Ok(&data[start as usize..end as usize])
    }

    /// Reads accessor `index` as floats, checking its type against `dims` and its component
    /// type against `components` (`(type, normalized)` pairs).
    pub fn read_floats(
        &mut self,
        root: &Root,
        index: usize,
        what: &str,
        dims: &[usize],
        components: &[(ComponentType, bool)],
    ) -> Result<Floats, LoadError> {
        let layout = Layout::of(root, index, what)?;
        if !dims.contains(&layout.dims)
            || !components.contains(&(layout.component, layout.normalized))
        {
            let allowed: Vec<String> = components
                .iter()
                .map(|&(c, n)| component_name(c, n))
                .collect();
            return Err(LoadError::Invalid(format!(
                "{what} (accessor {index}) has {} components of type {}; expected {} components \
                 of type {}",
                layout.dims,
                component_name(layout.component, layout.normalized),
                dims.iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
                    .join(" or "),
                allowed.join(", ")
            )));
        }
        let mut values = vec![0f32; layout.count * layout.dims];
        // Plain floats, by far the most common, get their own monomorphic copy of the loop.
        if layout.component == ComponentType::F32 {
            let decode = |b: &[u8]| f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            self.fill(root, index, what, &layout, &mut values, &decode)?;
        } else {
            let decode = component_decoder(layout.component, layout.normalized);
            self.fill(root, index, what, &layout, &mut values, &decode)?;
        }
        Ok(Floats {
            dims: layout.dims,
            values,
        })
    }

    /// Reads an index accessor (unsigned 8, 16 or 32-bit scalars).
    pub fn read_indices(
        &mut self,
        root: &Root,
        index: usize,
        what: &str,
    ) -> Result<Vec<u32>, LoadError> {
        let layout = Layout::of(root, index, what)?;
        if layout.dims != 1
            || !matches!(
                layout.component,
                ComponentType::U8 | ComponentType::U16 | ComponentType::U32
            )
        {
            return Err(LoadError::Invalid(format!(
                "{what} (accessor {index}) must be unsigned 8, 16 or 32-bit scalars, not {} \
                 components of type {}",
                layout.dims,
                component_name(layout.component, layout.normalized)
            )));
        }
        let mut values = vec![0u32; layout.count];
        match layout.component {
            ComponentType::U32 => {
                let decode = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
                self.fill(root, index, what, &layout, &mut values, &decode)?;
            }
            ComponentType::U16 => {
                let decode = |b: &[u8]| u32::from(u16::from_le_bytes([b[0], b[1]]));
                self.fill(root, index, what, &layout, &mut values, &decode)?;
            }
            _ => {
                let decode = |b: &[u8]| u32::from(b[0]);
                self.fill(root, index, what, &layout, &mut values, &decode)?;
            }
        }
        Ok(values)
    }

    /// Decodes the accessor's elements (and its sparse substitutions) into `out`, which holds
    /// `count × dims` zeros on entry (the value of an accessor without a buffer view).
    fn fill<T: Copy>(
        &mut self,
        root: &Root,
        index: usize,
        what: &str,
        layout: &Layout,
        out: &mut [T],
        decode: &impl Fn(&[u8]) -> T,
    ) -> Result<(), LoadError> {
        let accessor = &root.accessors[index];
        let size = layout.component_size;
        let element = size * layout.dims;
        if let Some(view_index) = accessor.buffer_view {
            let view_index = view_index.value();
            let stride = root
                .buffer_views
                .get(view_index)
                .and_then(|v| v.byte_stride)
                .map_or(element, |s| s.0);
            if stride < element {
                return Err(LoadError::Invalid(format!(
                    "{what} (accessor {index}): bufferView {view_index} has a byteStride of \
                     {stride}, smaller than one element ({element} bytes)"
                )));
            }
            let data = self.view(root, view_index)?;
            let offset = accessor.byte_offset.map_or(0, |o| o.0);
            check_span(
                what,
                index,
                view_index,
                data.len(),
                offset,
                stride,
                layout.count,
                element,
            )?;
            let offset = offset as usize;
            for (k, dst) in out.chunks_exact_mut(layout.dims).enumerate() {
                let src = &data[offset + k * stride..offset + k * stride + element];
                for (d, c) in dst.iter_mut().zip(src.chunks_exact(size)) {
                    *d = decode(c);
                }
            }
        }
        if let Some(sparse) = &accessor.sparse {
            let n = sparse.count.0;
            if n > layout.count as u64 {
                return Err(LoadError::Invalid(format!(
                    "{what} (accessor {index}) replaces {n} sparse elements of {}",
                    layout.count
                )));
            }
            let n = n as usize;
            let Checked::Valid(ic) = sparse.indices.component_type else {
                return Err(LoadError::Invalid(format!(
                    "{what} (accessor {index}): unknown sparse index component type"
                )));
            };
            let ic = ic.0;
            if !matches!(
                ic,
                ComponentType::U8 | ComponentType::U16 | ComponentType::U32
            ) {
                return Err(LoadError::Invalid(format!(
                    "{what} (accessor {index}): sparse indices must be unsigned integers"
                )));
            }
            let isize_ = ic.size();
            let iview = sparse.indices.buffer_view.value();
            let ioff = sparse.indices.byte_offset.0;
            let idata = self.view(root, iview)?.to_vec();
            check_span(what, index, iview, idata.len(), ioff, isize_, n, isize_)?;
            let vview = sparse.values.buffer_view.value();
            let voff = sparse.values.byte_offset.0;
            let vdata = self.view(root, vview)?;
            check_span(what, index, vview, vdata.len(), voff, element, n, element)?;
            let idecode = integer_decoder(ic);
            for k in 0..n {
                let at = ioff as usize + k * isize_;
                let target = idecode(&idata[at..at + isize_]) as usize;
                if target >= layout.count {
                    return Err(LoadError::Invalid(format!(
                        "{what} (accessor {index}): sparse index {target} is out of range \
                         ({} elements)",
                        layout.count
                    )));
                }
                let src = &vdata[voff as usize + k * element..voff as usize + (k + 1) * element];
                let dst = &mut out[target * layout.dims..(target + 1) * layout.dims];
                for (d, c) in dst.iter_mut().zip(src.chunks_exact(size)) {
                    *d = decode(c);
                }
            }
        }
        Ok(())
    }
}

/// Checks that `count` elements of `element` bytes, `stride` apart from `offset`, fit in a view
/// of `len` bytes.
#[allow(clippy::too_many_arguments)]
fn check_span(
    what: &str,
    accessor: usize,
    view: usize,
    len: usize,
    offset: u64,
    stride: usize,
    count: usize,
    element: usize,
) -> Result<(), LoadError> {
    if count == 0 {
        return Ok(());
    }
    let end = (count as u64 - 1)
        .checked_mul(stride as u64)
        .and_then(|b| b.checked_add(offset))
        .and_then(|b| b.checked_add(element as u64));
    match end {
        Some(end) if end <= len as u64 => Ok(()),
        _ => Err(LoadError::Invalid(format!(
            "{what} (accessor {accessor}) needs {count} elements of {element} bytes from byte \
             {offset} of bufferView {view}, which has only {len} bytes"
        ))),
    }
}

/// The checked shape of an accessor.
pub(super) struct Layout {
    pub count: usize,
    pub dims: usize,
    pub component: ComponentType,
    pub component_size: usize,
    pub normalized: bool,
}

impl Layout {
    pub fn of(root: &Root, index: usize, what: &str) -> Result<Self, LoadError> {
        let Some(accessor) = root.accessors.get(index) else {
            return Err(LoadError::Invalid(format!(
                "{what} refers to accessor {index}, but the file has only {} accessors",
                root.accessors.len()
            )));
        };
        let (Checked::Valid(kind), Checked::Valid(component)) =
            (accessor.type_, accessor.component_type)
        else {
            return Err(LoadError::Invalid(format!(
                "{what} (accessor {index}) has an unknown type or componentType"
            )));
        };
        let dims = match kind {
            Type::Scalar => 1,
            Type::Vec2 => 2,
            Type::Vec3 => 3,
            Type::Vec4 => 4,
            Type::Mat2 | Type::Mat3 | Type::Mat4 => {
                return Err(LoadError::Invalid(format!(
                    "{what} (accessor {index}) is a matrix, not a vertex attribute"
                )));
            }
        };
        let count = accessor.count.0;
        if count > MAX_ACCESSOR_ELEMENTS as u64 {
            return Err(LoadError::TooLarge {
                what: format!("{what} (accessor {index})"),
                bytes: count,
                limit: MAX_ACCESSOR_ELEMENTS as u64,
            });
        }
        Ok(Self {
            count: count as usize,
            dims,
            component: component.0,
            component_size: component.0.size(),
            normalized: accessor.normalized,
        })
    }
}

fn component_name(c: ComponentType, normalized: bool) -> String {
    let name = match c {
        ComponentType::I8 => "i8",
        ComponentType::U8 => "u8",
        ComponentType::I16 => "i16",
        ComponentType::U16 => "u16",
        ComponentType::U32 => "u32",
        ComponentType::F32 => "f32",
    };
    if normalized {
        format!("normalized {name}")
    } else {
        name.to_owned()
    }
}

fn component_decoder(c: ComponentType, normalized: bool) -> impl Fn(&[u8]) -> f32 {
    move |b: &[u8]| match (c, normalized) {
        (ComponentType::F32, _) => f32::from_le_bytes([b[0], b[1], b[2], b[3]]),
        (ComponentType::U8, true) => f32::from(b[0]) / 255.0,
        (ComponentType::U8, false) => f32::from(b[0]),
        (ComponentType::I8, true) => (f32::from(b[0] as i8) / 127.0).max(-1.0),
        (ComponentType::I8, false) => f32::from(b[0] as i8),
        (ComponentType::U16, true) => f32::from(u16::from_le_bytes([b[0], b[1]])) / 65535.0,
        (ComponentType::U16, false) => f32::from(u16::from_le_bytes([b[0], b[1]])),
        (ComponentType::I16, true) => {
            (f32::from(i16::from_le_bytes([b[0], b[1]])) / 32767.0).max(-1.0)
        }
        (ComponentType::I16, false) => f32::from(i16::from_le_bytes([b[0], b[1]])),
        (ComponentType::U32, _) => u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32,
    }
}

fn integer_decoder(c: ComponentType) -> impl Fn(&[u8]) -> u32 {
    move |b: &[u8]| match c {
        ComponentType::U8 | ComponentType::I8 => u32::from(b[0]),
        ComponentType::U16 | ComponentType::I16 => u32::from(u16::from_le_bytes([b[0], b[1]])),
        ComponentType::U32 | ComponentType::F32 => u32::from_le_bytes([b[0], b[1], b[2], b[3]]),
    }
}
