//! Why a file could not be loaded: one variant per part of the file at fault, each carrying
//! the indices and sizes its message names, so callers can tell causes apart without reading
//! the text.

use std::fmt;

use gltf::json::accessor::ComponentType;

use super::limits::{MAX_TRIANGLES, MAX_VERTICES};

/// Why a file could not be loaded. `Display` gives a message for the user, saying what to do.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum LoadError {
    /// Not a glTF file at all, or a damaged `.glb` container.
    NotGltf(String),
    /// The JSON does not parse or lacks the structure glTF requires.
    Json(String),
    /// `extensionsRequired` names geometry encodings this loader cannot decode: each
    /// extension's name, and the encodings they store (each once, in the same order).
    UnsupportedExtension {
        names: Vec<String>,
        features: Vec<String>,
    },
    /// A buffer refers to a file that was not supplied.
    MissingResource { what: String, uri: String },
    /// Buffer `index` is missing, has no data or holds fewer bytes than it declares.
    Buffer { index: usize, reason: BufferProblem },
    /// Buffer view `index` is missing or runs past the end of its buffer.
    BufferView { index: usize, reason: ViewProblem },
    /// Accessor `index` is missing, of the wrong type, or reads outside its buffer view;
    /// `what` names its use (`POSITION of mesh 'a' primitive 0`).
    Accessor {
        what: String,
        index: usize,
        reason: AccessorProblem,
    },
    /// A primitive's attributes do not fit together; `what` names it (`mesh 'a' primitive 0`).
    Primitive {
        what: String,
        reason: PrimitiveProblem,
    },
    /// The default scene is `index`, but the file has only `count` scenes.
    Scene { index: usize, count: usize },
    /// Node `index` is missing, repeated in the hierarchy, or refers to a missing mesh, or its
    /// transform is unusable.
    Node { index: usize, reason: NodeProblem },
    /// A vertex position is NaN or infinite.
    NonFinite(String),
    /// The scene holds nothing to break.
    NoTriangles(String),
    /// More than [`MAX_TRIANGLES`] triangles or [`MAX_VERTICES`] vertices.
    TooManyTriangles { triangles: u64, vertices: u64 },
    /// More than [`MAX_INPUT_BYTES`](super::MAX_INPUT_BYTES) bytes, or an accessor longer
    /// than [`MAX_ACCESSOR_ELEMENTS`](super::MAX_ACCESSOR_ELEMENTS).
    TooLarge {
        what: String,
        bytes: u64,
        limit: u64,
    },
}

/// What is wrong with a buffer.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum BufferProblem {
    /// A buffer view refers to it, but the file has only `count` buffers.
    Missing { count: usize },
    /// It has no `uri`, and the file is no `.glb` with a binary chunk.
    NoBinaryChunk,
    /// Its `data:` URI does not decode.
    DataUri(UriError),
    /// It holds `len` bytes, fewer than the `declared` byteLength.
    Short { declared: u64, len: usize },
    /// It is a meshopt fallback buffer (`"fallback": true`) with no data, and a buffer view
    /// that is not compressed reads from it.
    Fallback,
}

/// What is wrong with a buffer view.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum ViewProblem {
    /// The file has only `count` buffer views.
    Missing { count: usize },
    /// It covers bytes `start..end` of `buffer`, which holds only `len`.
    PastBuffer {
        buffer: usize,
        start: u64,
        end: u64,
        len: usize,
    },
    /// Its meshopt compression (`extension`: EXT_ or KHR_meshopt_compression) is malformed
    /// or does not decode: `detail` says how.
    Compressed {
        extension: &'static str,
        detail: String,
    },
}

/// What is wrong with an accessor.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum AccessorProblem {
    /// The file has only `count` accessors.
    Missing { count: usize },
    /// Its `type` or `componentType` is not one glTF defines.
    UnknownType,
    /// It holds matrices.
    Matrix,
    /// Its element shape is not one its use allows.
    WrongType {
        dims: usize,
        found: Component,
        expected_dims: Vec<usize>,
        expected: Vec<Component>,
    },
    /// Used as indices, it is not unsigned integer scalars.
    NotIndices { dims: usize, found: Component },
    /// Its buffer view's byteStride is smaller than one element.
    StrideTooSmall {
        view: usize,
        stride: usize,
        element: usize,
    },
    /// Its `count` elements from byte `offset` do not fit in the `len` bytes of its view.
    OutsideView {
        view: usize,
        offset: u64,
        count: usize,
        element: usize,
        len: usize,
    },
    /// It replaces more sparse elements (`sparse`) than it has (`count`).
    SparseCount { sparse: u64, count: usize },
    /// Its sparse indices have a componentType glTF does not define.
    SparseIndexType,
    /// Its sparse indices are not unsigned integers.
    SparseIndexSigned,
    /// A sparse index names element `target` of `count`.
    SparseIndexOutOfRange { target: usize, count: usize },
}

/// What is wrong with a primitive.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum PrimitiveProblem {
    /// It has no POSITION attribute.
    NoPositions,
    /// An attribute has `len` elements where POSITION has `positions`.
    CountMismatch {
        attribute: &'static str,
        len: usize,
        positions: usize,
    },
    /// Index number `at` is `value`, past the `vertices` of the primitive.
    IndexOutOfRange {
        at: usize,
        value: u32,
        vertices: usize,
    },
}

/// What is wrong with a node of the scene.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum NodeProblem {
    /// The scene refers to it, but the file has only `count` nodes.
    Missing { count: usize },
    /// It is reached twice: a cycle, or a node with two parents.
    Repeated,
    /// It refers to `mesh`, but the file has only `count` meshes.
    MissingMesh { mesh: usize, count: usize },
    /// Part of its transform is non-finite or degenerate.
    BadTransform(TransformPart),
}

/// The part of a node's transform at fault.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TransformPart {
    Matrix,
    Rotation,
    TranslationOrScale,
}

/// Why a `data:` URI does not decode.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum UriError {
    /// No ',' separates the header from the payload.
    NoPayload,
    /// The payload is declared base64 but is not.
    Base64(base64::DecodeError),
}

/// The storage of an accessor's components.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Component {
    pub ty: ComponentType,
    /// Integers mapped to [0, 1] or [−1, 1].
    pub normalized: bool,
}

impl Component {
    /// Plain 32-bit floats.
    pub const F32: Self = Self::new(ComponentType::F32, false);

    pub const fn new(ty: ComponentType, normalized: bool) -> Self {
        Self { ty, normalized }
    }
}

impl fmt::Display for Component {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let name = match self.ty {
            ComponentType::I8 => "i8",
            ComponentType::U8 => "u8",
            ComponentType::I16 => "i16",
            ComponentType::U16 => "u16",
            ComponentType::U32 => "u32",
            ComponentType::F32 => "f32",
        };
        if self.normalized {
            write!(f, "normalized {name}")
        } else {
            f.write_str(name)
        }
    }
}

impl fmt::Display for TransformPart {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Matrix => "matrix",
            Self::Rotation => "rotation",
            Self::TranslationOrScale => "translation or scale",
        })
    }
}

impl fmt::Display for UriError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoPayload => f.write_str("a data: URI without a ',' before its payload"),
            Self::Base64(e) => write!(f, "a data: URI that is not valid base64 ({e})"),
        }
    }
}

/// How to decompress a Draco file for the command line (the page and the widget decode Draco
/// themselves, with Google's decoder).
const DECOMPRESS_DRACO: &str = ", or decompress it with `npx @gltf-transform/cli copy in.glb \
     out.glb` (glTF-Transform decodes Draco on reading and writes the plain form); the web page \
     and the <blast-view> widget load Draco files as they are";

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NotGltf(m) | Self::NonFinite(m) | Self::NoTriangles(m) => f.write_str(m),
            Self::Json(m) => write!(f, "the glTF JSON is invalid: {m}"),
            Self::UnsupportedExtension { names, features } => {
                write!(
                    f,
                    "the file requires the glTF extension{} {}, which this loader cannot \
                     decode ({}): re-export the model without {}",
                    if names.len() == 1 { "" } else { "s" },
                    joined(names, ", "),
                    joined(features, ", "),
                    joined(features, " or "),
                )?;
                if names.iter().any(|n| n == "KHR_draco_mesh_compression") {
                    f.write_str(DECOMPRESS_DRACO)?;
                }
                Ok(())
            }
            Self::MissingResource { what, uri } => write!(
                f,
                "{what} refers to the file '{uri}', which was not supplied: load it together \
                 with the .gltf file, or export a .glb, which embeds it"
            ),
            Self::TooManyTriangles {
                triangles,
                vertices,
            } => write!(
                f,
                "the scene has {triangles} triangles and {vertices} vertices, more than the \
                 limits of {MAX_TRIANGLES} triangles and {MAX_VERTICES} vertices: simplify \
                 (decimate) the model and try again"
            ),
            Self::TooLarge { what, bytes, limit } => write!(
                f,
                "{what} is too large ({bytes}, limit {limit}): simplify or split the model"
            ),
            Self::Buffer { index, reason } => {
                f.write_str(INVALID)?;
                fmt_buffer(f, *index, reason)
            }
            Self::BufferView { index, reason } => {
                f.write_str(INVALID)?;
                fmt_view(f, *index, reason)
            }
            Self::Accessor {
                what,
                index,
                reason,
            } => {
                f.write_str(INVALID)?;
                fmt_accessor(f, what, *index, reason)
            }
            Self::Primitive { what, reason } => {
                f.write_str(INVALID)?;
                fmt_primitive(f, what, reason)
            }
            Self::Scene { index, count } => write!(
                f,
                "{INVALID}the default scene is {index}, but the file has {count} scenes"
            ),
            Self::Node { index, reason } => {
                f.write_str(INVALID)?;
                fmt_node(f, *index, reason)
            }
        }
    }
}

/// The start of every message about the file's structure.
const INVALID: &str = "the glTF file is invalid: ";

fn fmt_buffer(f: &mut fmt::Formatter<'_>, index: usize, reason: &BufferProblem) -> fmt::Result {
    match reason {
        BufferProblem::Missing { count } => write!(
            f,
            "a bufferView refers to buffer {index}, but the file has {count} buffers"
        ),
        BufferProblem::NoBinaryChunk => write!(
            f,
            "buffer {index} has no uri, so it must be the binary chunk of a .glb, and this file \
             has none"
        ),
        BufferProblem::DataUri(e) => write!(f, "buffer {index} has {e}"),
        BufferProblem::Short { declared, len } => write!(
            f,
            "buffer {index} declares {declared} bytes but holds only {len} (truncated or wrong \
             file?)"
        ),
        BufferProblem::Fallback => write!(
            f,
            "buffer {index} is the empty fallback of meshopt-compressed data, yet a bufferView \
             that is not compressed reads from it"
        ),
    }
}

fn fmt_view(f: &mut fmt::Formatter<'_>, index: usize, reason: &ViewProblem) -> fmt::Result {
    match reason {
        ViewProblem::Missing { count } => write!(
            f,
            "bufferView {index} does not exist (the file has {count})"
        ),
        ViewProblem::PastBuffer {
            buffer,
            start,
            end,
            len,
        } => write!(
            f,
            "bufferView {index} covers bytes {start}..{end} of buffer {buffer}, which has only \
             {len} bytes"
        ),
        ViewProblem::Compressed { extension, detail } => {
            write!(f, "bufferView {index} ({extension}): {detail}")
        }
    }
}

fn fmt_accessor(
    f: &mut fmt::Formatter<'_>,
    what: &str,
    index: usize,
    reason: &AccessorProblem,
) -> fmt::Result {
    match reason {
        AccessorProblem::Missing { count } => write!(
            f,
            "{what} refers to accessor {index}, but the file has only {count} accessors"
        ),
        AccessorProblem::UnknownType => write!(
            f,
            "{what} (accessor {index}) has an unknown type or componentType"
        ),
        AccessorProblem::Matrix => write!(
            f,
            "{what} (accessor {index}) is a matrix, not a vertex attribute"
        ),
        AccessorProblem::WrongType {
            dims,
            found,
            expected_dims,
            expected,
        } => write!(
            f,
            "{what} (accessor {index}) has {dims} components of type {found}; expected {} \
             components of type {}",
            joined(expected_dims, " or "),
            joined(expected, ", "),
        ),
        AccessorProblem::NotIndices { dims, found } => write!(
            f,
            "{what} (accessor {index}) must be unsigned 8, 16 or 32-bit scalars, not {dims} \
             components of type {found}"
        ),
        AccessorProblem::StrideTooSmall {
            view,
            stride,
            element,
        } => write!(
            f,
            "{what} (accessor {index}): bufferView {view} has a byteStride of {stride}, smaller \
             than one element ({element} bytes)"
        ),
        AccessorProblem::OutsideView {
            view,
            offset,
            count,
            element,
            len,
        } => write!(
            f,
            "{what} (accessor {index}) needs {count} elements of {element} bytes from byte \
             {offset} of bufferView {view}, which has only {len} bytes"
        ),
        AccessorProblem::SparseCount { sparse, count } => write!(
            f,
            "{what} (accessor {index}) replaces {sparse} sparse elements of {count}"
        ),
        AccessorProblem::SparseIndexType => write!(
            f,
            "{what} (accessor {index}): unknown sparse index component type"
        ),
        AccessorProblem::SparseIndexSigned => write!(
            f,
            "{what} (accessor {index}): sparse indices must be unsigned integers"
        ),
        AccessorProblem::SparseIndexOutOfRange { target, count } => write!(
            f,
            "{what} (accessor {index}): sparse index {target} is out of range ({count} elements)"
        ),
    }
}

fn joined<T: fmt::Display>(items: &[T], separator: &str) -> String {
    items
        .iter()
        .map(ToString::to_string)
        .collect::<Vec<_>>()
        .join(separator)
}

fn fmt_primitive(f: &mut fmt::Formatter<'_>, what: &str, reason: &PrimitiveProblem) -> fmt::Result {
    match reason {
        PrimitiveProblem::NoPositions => {
            write!(f, "{what} has no POSITION attribute, which glTF requires")
        }
        PrimitiveProblem::CountMismatch {
            attribute,
            len,
            positions,
        } => write!(
            f,
            "{attribute} of {what} has {len} elements but POSITION has {positions}"
        ),
        PrimitiveProblem::IndexOutOfRange {
            at,
            value,
            vertices,
        } => write!(
            f,
            "{what}: index {at} is {value}, out of range for its {vertices} vertices"
        ),
    }
}

fn fmt_node(f: &mut fmt::Formatter<'_>, index: usize, reason: &NodeProblem) -> fmt::Result {
    match reason {
        NodeProblem::Missing { count } => write!(
            f,
            "the scene refers to node {index}, but the file has {count} nodes"
        ),
        NodeProblem::Repeated => write!(
            f,
            "node {index} appears twice in the scene's hierarchy (a cycle or a node with two \
             parents)"
        ),
        NodeProblem::MissingMesh { mesh, count } => write!(
            f,
            "node {index} refers to mesh {mesh}, but the file has {count} meshes"
        ),
        NodeProblem::BadTransform(part) => {
            write!(f, "node {index} has a non-finite or degenerate {part}")
        }
    }
}

impl std::error::Error for LoadError {}
