//! The size limits that keep a hostile or oversized file from exhausting memory.

/// Largest accepted input file, and largest buffer: 512 MiB.
pub const MAX_INPUT_BYTES: usize = 512 << 20;
/// Largest accepted number of triangles in the scene (counted before degenerate ones are
/// dropped, over all instances of each mesh).
pub const MAX_TRIANGLES: usize = 5_000_000;
/// Largest accepted number of vertices in the scene (over all instances).
pub const MAX_VERTICES: usize = 8_000_000;
/// Largest accepted element count of one accessor.
pub const MAX_ACCESSOR_ELEMENTS: usize = 3 * MAX_TRIANGLES + 2;
