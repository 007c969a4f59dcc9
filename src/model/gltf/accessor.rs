//! Accessor decoding: typed elements out of buffer views, dense and sparse, with every byte
//! range checked before it is read. The layout follows the glTF 2.0 specification §3.6:
//!
//! ```text
//!   element k of an accessor starts at  view.byteOffset + accessor.byteOffset + k · stride
//!   stride = view.byteStride, or the element size when the view has none
//!   normalised integers: u8 / 255, u16 / 65535, max(i8 / 127, −1), max(i16 / 32767, −1)
//!   sparse: element indices[k] is replaced by values[k], for k < sparse.count
//! ```

use gltf::json::accessor::{ComponentType, Type};
use gltf::json::validation::Checked;
use gltf::json::{Accessor, Root};

use super::buffers::Buffers;
use super::error::{AccessorProblem, Component, LoadError};
use super::limits::MAX_ACCESSOR_ELEMENTS;

/// A decoded accessor: `count` elements of `dims` floats each, flattened.
pub(super) struct Floats {
    pub dims: usize,
    pub values: Vec<f32>,
}

/// Reads accessor `index` as floats, checking its type against `dims` and its components
/// against `components`; `what` names its use in errors.
pub(super) fn read_floats(
    buffers: &mut Buffers<'_>,
    root: &Root,
    index: usize,
    what: &str,
    dims: &[usize],
    components: &[Component],
) -> Result<Floats, LoadError> {
    let reading = Reading::open(root, index, what)?;
    let layout = &reading.layout;
    if !dims.contains(&layout.dims) || !components.contains(&layout.component) {
        return Err(reading.error(AccessorProblem::WrongType {
            dims: layout.dims,
            found: layout.component,
            expected_dims: dims.to_vec(),
            expected: components.to_vec(),
        }));
    }
    let mut values = vec![0f32; layout.count * layout.dims];
    // Plain floats, by far the most common, get their own monomorphic copy of the loop.
    if layout.component.ty == ComponentType::F32 {
        let decode = |b: &[u8]| f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        reading.fill(buffers, &mut values, &decode)?;
    } else {
        let decode = component_decoder(layout.component);
        reading.fill(buffers, &mut values, &decode)?;
    }
    Ok(Floats {
        dims: layout.dims,
        values,
    })
}

/// Reads an index accessor (unsigned 8, 16 or 32-bit scalars).
pub(super) fn read_indices(
    buffers: &mut Buffers<'_>,
    root: &Root,
    index: usize,
    what: &str,
) -> Result<Vec<u32>, LoadError> {
    let reading = Reading::open(root, index, what)?;
    let layout = &reading.layout;
    if layout.dims != 1 || !is_unsigned(layout.component.ty) {
        return Err(reading.error(AccessorProblem::NotIndices {
            dims: layout.dims,
            found: layout.component,
        }));
    }
    let mut values = vec![0u32; layout.count];
    match layout.component.ty {
        ComponentType::U32 => {
            let decode = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
            reading.fill(buffers, &mut values, &decode)?;
        }
        ComponentType::U16 => {
            let decode = |b: &[u8]| u32::from(u16::from_le_bytes([b[0], b[1]]));
            reading.fill(buffers, &mut values, &decode)?;
        }
        _ => {
            let decode = |b: &[u8]| u32::from(b[0]);
            reading.fill(buffers, &mut values, &decode)?;
        }
    }
    Ok(values)
}

/// The checked shape of an accessor.
struct Layout {
    count: usize,
    dims: usize,
    component: Component,
    component_size: usize,
}

impl Layout {
    /// The shape of `accessor` (number `index`, used as `what`), once its type and count
    /// are checked.
    fn of(accessor: &Accessor, index: usize, what: &str) -> Result<Self, LoadError> {
        let (Checked::Valid(kind), Checked::Valid(component)) =
            (accessor.type_, accessor.component_type)
        else {
            return Err(accessor_error(what, index, AccessorProblem::UnknownType));
        };
        let dims = match kind {
            Type::Scalar => 1,
            Type::Vec2 => 2,
            Type::Vec3 => 3,
            Type::Vec4 => 4,
            Type::Mat2 | Type::Mat3 | Type::Mat4 => {
                return Err(accessor_error(what, index, AccessorProblem::Matrix));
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
            component: Component::new(component.0, accessor.normalized),
            component_size: component.0.size(),
        })
    }

    /// Bytes of one element.
    fn element(&self) -> usize {
        self.component_size * self.dims
    }
}

fn accessor_error(what: &str, index: usize, reason: AccessorProblem) -> LoadError {
    LoadError::Accessor {
        what: what.to_owned(),
        index,
        reason,
    }
}

/// One accessor being read, with what it is used for (for errors).
struct Reading<'r> {
    root: &'r Root,
    index: usize,
    what: &'r str,
    accessor: &'r Accessor,
    layout: Layout,
}

impl<'r> Reading<'r> {
    /// Looks accessor `index` up and checks its type and count.
    fn open(root: &'r Root, index: usize, what: &'r str) -> Result<Self, LoadError> {
        let Some(accessor) = root.accessors.get(index) else {
            let count = root.accessors.len();
            return Err(accessor_error(
                what,
                index,
                AccessorProblem::Missing { count },
            ));
        };
        Ok(Self {
            root,
            index,
            what,
            accessor,
            layout: Layout::of(accessor, index, what)?,
        })
    }

    fn error(&self, reason: AccessorProblem) -> LoadError {
        accessor_error(self.what, self.index, reason)
    }

    /// Decodes the accessor's elements (and its sparse substitutions) into `out`, which holds
    /// `count × dims` zeros on entry (the value of an accessor without a buffer view).
    fn fill<T: Copy>(
        &self,
        buffers: &mut Buffers<'_>,
        out: &mut [T],
        decode: &impl Fn(&[u8]) -> T,
    ) -> Result<(), LoadError> {
        if let Some(view) = self.accessor.buffer_view {
            self.fill_dense(buffers, view.value(), out, decode)?;
        }
        if let Some(sparse) = &self.accessor.sparse {
            self.fill_sparse(buffers, sparse, out, decode)?;
        }
        Ok(())
    }

    /// Decodes the elements stored in buffer view `view`, `stride` bytes apart.
    fn fill_dense<T: Copy>(
        &self,
        buffers: &mut Buffers<'_>,
        view: usize,
        out: &mut [T],
        decode: &impl Fn(&[u8]) -> T,
    ) -> Result<(), LoadError> {
        let layout = &self.layout;
        let element = layout.element();
        let stride = self
            .root
            .buffer_views
            .get(view)
            .and_then(|v| v.byte_stride)
            .map_or(element, |s| s.0);
        if stride < element {
            return Err(self.error(AccessorProblem::StrideTooSmall {
                view,
                stride,
                element,
            }));
        }
        let data = buffers.view(self.root, view)?;
        let offset = self.accessor.byte_offset.map_or(0, |o| o.0);
        self.check_span(view, data.len(), offset, stride, layout.count)?;
        let offset = offset as usize;
        for (k, dst) in out.chunks_exact_mut(layout.dims).enumerate() {
            let src = &data[offset + k * stride..offset + k * stride + element];
            for (d, c) in dst.iter_mut().zip(src.chunks_exact(layout.component_size)) {
                *d = decode(c);
            }
        }
        Ok(())
    }

    /// Replaces the elements that the sparse section lists by its values.
    fn fill_sparse<T: Copy>(
        &self,
        buffers: &mut Buffers<'_>,
        sparse: &gltf::json::accessor::sparse::Sparse,
        out: &mut [T],
        decode: &impl Fn(&[u8]) -> T,
    ) -> Result<(), LoadError> {
        let layout = &self.layout;
        let n = sparse.count.0;
        if n > layout.count as u64 {
            return Err(self.error(AccessorProblem::SparseCount {
                sparse: n,
                count: layout.count,
            }));
        }
        let n = n as usize;
        let Checked::Valid(index_type) = sparse.indices.component_type else {
            return Err(self.error(AccessorProblem::SparseIndexType));
        };
        let index_type = index_type.0;
        if !is_unsigned(index_type) {
            return Err(self.error(AccessorProblem::SparseIndexSigned));
        }
        let index_size = index_type.size();
        let iview = sparse.indices.buffer_view.value();
        let ioff = sparse.indices.byte_offset.0;
        let idata = buffers.view(self.root, iview)?.to_vec();
        self.check_span_of(iview, idata.len(), ioff, index_size, n, index_size)?;
        let element = layout.element();
        let vview = sparse.values.buffer_view.value();
        let voff = sparse.values.byte_offset.0;
        let vdata = buffers.view(self.root, vview)?;
        self.check_span(vview, vdata.len(), voff, element, n)?;
        let index_of = integer_decoder(index_type);
        for k in 0..n {
            let at = ioff as usize + k * index_size;
            let target = index_of(&idata[at..at + index_size]) as usize;
            if target >= layout.count {
                return Err(self.error(AccessorProblem::SparseIndexOutOfRange {
                    target,
                    count: layout.count,
                }));
            }
            let src = &vdata[voff as usize + k * element..voff as usize + (k + 1) * element];
            let dst = &mut out[target * layout.dims..(target + 1) * layout.dims];
            for (d, c) in dst.iter_mut().zip(src.chunks_exact(layout.component_size)) {
                *d = decode(c);
            }
        }
        Ok(())
    }

    /// Checks that `count` of this accessor's elements, `stride` apart from `offset`, fit in
    /// a view of `len` bytes.
    fn check_span(
        &self,
        view: usize,
        len: usize,
        offset: u64,
        stride: usize,
        count: usize,
    ) -> Result<(), LoadError> {
        self.check_span_of(view, len, offset, stride, count, self.layout.element())
    }

    /// Checks that `count` items of `element` bytes, `stride` apart from `offset`, fit in a
    /// view of `len` bytes.
    fn check_span_of(
        &self,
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
            _ => Err(self.error(AccessorProblem::OutsideView {
                view,
                offset,
                count,
                element,
                len,
            })),
        }
    }
}

fn is_unsigned(c: ComponentType) -> bool {
    matches!(
        c,
        ComponentType::U8 | ComponentType::U16 | ComponentType::U32
    )
}

fn component_decoder(c: Component) -> impl Fn(&[u8]) -> f32 {
    move |b: &[u8]| match (c.ty, c.normalized) {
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
