//! The topology of a cut: which outer triangles meet across a welded edge, the islands they
//! form inside one cell, and the fragments' numbering.
//!
//! ```text
//! incidence    geometric vertex → the triangles around it (edge lookups without a hash map)
//! edge flags   per triangle edge: crack (another cell across), border (nothing across)
//! components   union-find over triangles sharing a welded edge inside one cell
//! numbering    one fragment per component, ordered by (cell, first triangle)
//! ```

use super::cut::OutTri;

/// Geometric vertex → the triangles around it, so that the triangles across an edge are
/// found without a hash map.
pub(super) struct Incidence<'t> {
    pub(super) tris: &'t [OutTri],
    /// Entries of vertex g: `entries[start[g]..start[g + 1]]`.
    pub(super) start: Vec<u32>,
    /// (triangle, next corner, previous corner): edge lookups stay in this array.
    pub(super) entries: Vec<[u32; 3]>,
}

impl<'t> Incidence<'t> {
    pub(super) fn new(tris: &'t [OutTri], ngeo: usize) -> Self {
        let mut start = vec![0u32; ngeo + 1];
        for t in tris {
            for &g in &t.geo {
                start[g as usize + 1] += 1;
            }
        }
        for k in 0..ngeo {
            start[k + 1] += start[k];
        }
        let mut fill = start.clone();
        let mut entries = vec![[0u32; 3]; tris.len() * 3];
        for (i, t) in tris.iter().enumerate() {
            for k in 0..3 {
                let g = t.geo[k] as usize;
                entries[fill[g] as usize] = [i as u32, t.geo[(k + 1) % 3], t.geo[(k + 2) % 3]];
                fill[g] += 1;
            }
        }
        Self {
            tris,
            start,
            entries,
        }
    }

    /// The other triangles sharing edge k (corner k → corner k+1) of triangle `t`.
    pub(super) fn neighbours(&self, t: usize, k: usize) -> impl Iterator<Item = u32> + '_ {
        let (a, b) = (self.tris[t].geo[k], self.tris[t].geo[(k + 1) % 3]);
        self.entries[self.start[a as usize] as usize..self.start[a as usize + 1] as usize]
            .iter()
            .filter(move |e| (e[1] == b || e[2] == b) && e[0] as usize != t)
            .map(|e| e[0])
    }
}

/// Edge flags of every triangle (bit k: edge k is a boundary edge, bit 3 + k: a crack edge)
/// and the union-find forest joining triangles across edges inside one cell.
///
/// A neighbour in the same cell is in the same fragment (fragments are the cells'
/// edge-connected components), so one pass over the edges serves both the flags and the
/// components.
pub(super) fn edge_flags(incidence: &Incidence<'_>) -> (Vec<u8>, Vec<u32>) {
    let tris = incidence.tris;
    let mut parent: Vec<u32> = (0..tris.len() as u32).collect();
    let mut flags = vec![0u8; tris.len()];
    for t in 0..tris.len() {
        let mut fl = 0u8;
        for k in 0..3 {
            let (mut same, mut other) = (false, false);
            for u in incidence.neighbours(t, k) {
                if tris[u as usize].cell != tris[t].cell {
                    other = true;
                    continue;
                }
                same = true;
                if (u as usize) > t {
                    let (ra, rb) = (find(&mut parent, t as u32), find(&mut parent, u));
                    if ra != rb {
                        parent[ra.max(rb) as usize] = ra.min(rb);
                    }
                }
            }
            if !same {
                fl |= 1 << k;
                if other {
                    fl |= 1 << (3 + k);
                }
            }
        }
        flags[t] = fl;
    }
    (flags, parent)
}

/// The pieces of the cells, before small islands merge.
pub(super) struct Components {
    /// Component of each triangle.
    pub(super) of_tri: Vec<u32>,
    /// Cell of each component.
    pub(super) cell: Vec<u32>,
    /// Outer area of each component (m²).
    pub(super) area: Vec<f64>,
    /// Each cell's largest component, its main piece (`u32::MAX` for an empty cell).
    pub(super) main_of_cell: Vec<u32>,
}

impl Components {
    pub(super) fn len(&self) -> usize {
        self.cell.len()
    }

    pub(super) fn is_main(&self, c: usize) -> bool {
        self.main_of_cell[self.cell[c] as usize] == c as u32
    }
}

/// Fragment numbers: the surviving components ordered by (cell, main piece first, first
/// appearance).
pub(super) struct Numbering {
    /// Component of each fragment.
    pub(super) order: Vec<u32>,
    /// Fragment of each triangle.
    pub(super) of_tri: Vec<u32>,
    /// 0 for the first fragment of its cell, then 1, 2, …
    pub(super) island: Vec<u32>,
    /// Cells with at least one fragment.
    pub(super) cells_nonempty: usize,
}

impl Numbering {
    /// Numbers the components that are their own root in `comp_root` (those no island was
    /// merged away from).
    pub(super) fn new(comps: &Components, comp_root: &[u32]) -> Self {
        let ncomp = comps.len();
        let mut order: Vec<u32> = (0..ncomp as u32)
            .filter(|&c| comp_root[c as usize] == c)
            .collect();
        order.sort_by_key(|&c| (comps.cell[c as usize], !comps.is_main(c as usize), c));
        let mut frag_of_comp = vec![0u32; ncomp];
        let mut island = Vec::with_capacity(order.len());
        let mut cells_nonempty = 0;
        for (f, &c) in order.iter().enumerate() {
            frag_of_comp[c as usize] = f as u32;
            let first = f == 0 || comps.cell[order[f - 1] as usize] != comps.cell[c as usize];
            if first {
                cells_nonempty += 1;
                island.push(0);
            } else {
                island.push(island[f - 1] + 1);
            }
        }
        let of_tri = comps
            .of_tri
            .iter()
            .map(|&c| frag_of_comp[comp_root[c as usize] as usize])
            .collect();
        Self {
            order,
            of_tri,
            island,
            cells_nonempty,
        }
    }

    pub(super) fn len(&self) -> usize {
        self.order.len()
    }
}

/// Recomputes the edge flags from the final fragments: borders between a merged island and
/// its new fragment are no longer cracks.
pub(super) fn reflag_merged_borders(incidence: &Incidence<'_>, frag: &[u32], flags: &mut [u8]) {
    for t in 0..flags.len() {
        if flags[t] == 0 {
            continue;
        }
        let mut fl = 0u8;
        for k in 0..3 {
            let (mut same, mut other) = (false, false);
            for u in incidence.neighbours(t, k) {
                if frag[u as usize] == frag[t] {
                    same = true;
                } else {
                    other = true;
                }
            }
            if !same {
                fl |= 1 << k;
                if other {
                    fl |= 1 << (3 + k);
                }
            }
        }
        flags[t] = fl;
    }
}

/// Triangles grouped by fragment, input order kept: fragment f's are
/// `by_frag[start[f]..start[f + 1]]`.
pub(super) fn group_by_fragment(frag: &[u32], nfrag: usize) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; nfrag + 1];
    for &f in frag {
        start[f as usize + 1] += 1;
    }
    for k in 0..nfrag {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut by_frag = vec![0u32; frag.len()];
    for (t, &f) in frag.iter().enumerate() {
        by_frag[fill[f as usize] as usize] = t as u32;
        fill[f as usize] += 1;
    }
    (start, by_frag)
}

pub(super) fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[parent[x as usize] as usize];
        parent[x as usize] = p;
        x = p;
    }
    x
}
