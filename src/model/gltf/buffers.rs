//! The file's buffers (the `.glb` binary chunk, `data:` URIs, caller-supplied files), loaded
//! on first use, and the buffer views cut from them, or decoded where they are compressed
//! with meshopt (each once).
//!
//! Every offset and length is checked in `u64`, so sums cannot wrap, before a byte is read.

use std::borrow::Cow;

use gltf::json::Root;

use super::error::{BufferProblem, LoadError, ViewProblem};
use super::limits::MAX_INPUT_BYTES;
use super::meshopt::Compression;
use super::resources::{decode_data_uri, find_resource, Resources};

/// The file's buffers, loaded on first use.
pub(super) struct Buffers<'a> {
    bin: Option<&'a [u8]>,
    resources: &'a dyn Resources,
    loaded: Vec<Option<Cow<'a, [u8]>>>,
    compression: Compression,
    /// The decoded bytes of each compressed view, once decoded.
    decoded: Vec<Option<Vec<u8>>>,
    /// Bytes decoded so far, all views together (at most [`MAX_INPUT_BYTES`]).
    decoded_total: usize,
}

impl<'a> Buffers<'a> {
    pub fn new(
        root: &Root,
        bin: Option<&'a [u8]>,
        resources: &'a dyn Resources,
        compression: Compression,
    ) -> Self {
        Self {
            bin,
            resources,
            loaded: vec![None; root.buffers.len()],
            compression,
            decoded: vec![None; root.buffer_views.len()],
            decoded_total: 0,
        }
    }

    /// The bytes of buffer `index`, cut to its declared `byteLength`.
    pub fn get(&mut self, root: &Root, index: usize) -> Result<&[u8], LoadError> {
        let Some(buffer) = root.buffers.get(index) else {
            return Err(LoadError::Buffer {
                index,
                reason: BufferProblem::Missing {
                    count: root.buffers.len(),
                },
            });
        };
        if self.loaded[index].is_none() {
            let fallback = self.compression.fallback.get(index).copied();
            if fallback == Some(true) && buffer.uri.is_none() {
                return Err(LoadError::Buffer {
                    index,
                    reason: BufferProblem::Fallback,
                });
            }
            let data = self.fetch(index, buffer.uri.as_deref())?;
            self.loaded[index] = Some(cut_to_declared(index, data, buffer.byte_length.0)?);
        }
        Ok(self.loaded[index].as_deref().unwrap_or(&[]))
    }

    /// The whole data behind buffer `index`: the binary chunk when it has no `uri`, else its
    /// `data:` URI decoded, else the caller's file.
    fn fetch(&self, index: usize, uri: Option<&str>) -> Result<Cow<'a, [u8]>, LoadError> {
        let data = match uri {
            None => Cow::Borrowed(self.bin.ok_or(LoadError::Buffer {
                index,
                reason: BufferProblem::NoBinaryChunk,
            })?),
            Some(uri) => match decode_data_uri(uri) {
                Some(Ok(bytes)) => Cow::Owned(bytes),
                Some(Err(e)) => {
                    return Err(LoadError::Buffer {
                        index,
                        reason: BufferProblem::DataUri(e),
                    });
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
        Ok(data)
    }

    /// The bytes of buffer view `index`, bounds-checked against its buffer, or decoded from
    /// their meshopt encoding.
    pub fn view(&mut self, root: &Root, index: usize) -> Result<&[u8], LoadError> {
        let Some(view) = root.buffer_views.get(index) else {
            return Err(LoadError::BufferView {
                index,
                reason: ViewProblem::Missing {
                    count: root.buffer_views.len(),
                },
            });
        };
        if let Some(compressed) = self.compression.views.get(index).cloned().flatten() {
            if self.decoded[index].is_none() {
                let total = self.decoded_total + compressed.decoded_len();
                if total > MAX_INPUT_BYTES {
                    return Err(LoadError::TooLarge {
                        what: "the decompressed buffer views".to_owned(),
                        bytes: total as u64,
                        limit: MAX_INPUT_BYTES as u64,
                    });
                }
                self.decoded_total = total;
                let (buffer, start) = (compressed.buffer, compressed.byte_offset);
                let source = self.range(root, index, buffer, start, compressed.byte_length)?;
                let bytes = compressed
                    .decode(source)
                    .map_err(|detail| LoadError::BufferView {
                        index,
                        reason: ViewProblem::Compressed {
                            extension: compressed.extension,
                            detail,
                        },
                    })?;
                self.decoded[index] = Some(bytes);
            }
            return Ok(self.decoded[index].as_deref().unwrap_or(&[]));
        }
        let start = view.byte_offset.map_or(0, |o| o.0);
        self.range(root, index, view.buffer.value(), start, view.byte_length.0)
    }

    /// Bytes `start..start + length` of `buffer`, which view `index` reads.
    fn range(
        &mut self,
        root: &Root,
        index: usize,
        buffer: usize,
        start: u64,
        length: u64,
    ) -> Result<&[u8], LoadError> {
        let data = self.get(root, buffer)?;
        let end = start.saturating_add(length);
        if end > data.len() as u64 {
            return Err(LoadError::BufferView {
                index,
                reason: ViewProblem::PastBuffer {
                    buffer,
                    start,
                    end,
                    len: data.len(),
                },
            });
        }
        Ok(&data[start as usize..end as usize])
    }
}

/// Buffer `index`'s data cut to its `declared` byteLength, which it must reach.
fn cut_to_declared(
    index: usize,
    data: Cow<'_, [u8]>,
    declared: u64,
) -> Result<Cow<'_, [u8]>, LoadError> {
    if (data.len() as u64) < declared {
        return Err(LoadError::Buffer {
            index,
            reason: BufferProblem::Short {
                declared,
                len: data.len(),
            },
        });
    }
    Ok(match data {
        Cow::Borrowed(b) => Cow::Borrowed(&b[..declared as usize]),
        Cow::Owned(mut v) => {
            v.truncate(declared as usize);
            Cow::Owned(v)
        }
    })
}
