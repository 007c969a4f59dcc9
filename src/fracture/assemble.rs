//! From cut triangles to fragments: islands, crack edges, shells, the render mesh.
//!
//! ```text
//! islands      union-find over outer triangles sharing a welded edge inside one cell
//! fragment     one per connected component, ordered by (cell, first triangle)
//! boundary     an edge no other triangle of the same fragment shares
//! crack edge   a boundary edge that some triangle of another fragment shares
//! inner        outer vertex p ↦ p − t(p) · n̂(p), n̂ = area-weighted normal of the welded vertex,
//!              t(p) = min(thickness, ½ local radius of curvature)
//! side wall    per boundary edge a→b: quad (a, a′, b′, b), facing away from the fragment
//! ```

use crate::math::{lesser, Length};
use std::ops::Range;

use glam::{Vec2, Vec3, Vec4};

use super::cut::{Cut, OutTri};
use super::islands::{
    edge_flags, find, group_by_fragment, reflag_merged_borders, Components, Incidence, Numbering,
};
use super::{Fragment, RenderMesh, SurfaceKind, NO_CRACK};
use crate::model::Mesh;
use crate::sim::FragmentShape;

pub struct Assembly<'a> {
    pub mesh: &'a Mesh,
    pub cut: &'a Cut,
    /// Shell thickness (m), 0 for a bare surface.
    pub thickness: f32,
    /// Whether disconnected pieces of one cell become separate fragments.
    pub split_islands: bool,
    /// Islands below this area (m²) merge into a neighbour; 0 keeps them all.
    pub min_island_area: f64,
    pub interior_material: u32,
    /// Welded representative of each input vertex.
    pub rep: &'a [u32],
}

pub struct Assembled {
    pub render: RenderMesh,
    pub fragments: Vec<Fragment>,
    pub islands: usize,
    pub islands_merged: usize,
    pub cells_nonempty: usize,
}

/// Corner attributes of an outer triangle.
struct Corner {
    normal: Vec3,
    uv: Vec2,
    color: Vec4,
    /// Inner surface = outer − this (m; zero without a shell).
    offset: Vec3,
}

impl Assembly<'_> {
    /// Islands, fragments, crack edges, shell offsets, then the render mesh; `progress`
    /// hears the fraction of this done after each of those.
    pub fn run(&self, progress: &mut dyn FnMut(f32)) -> Assembled {
        let cut = self.cut;
        let tris = &cut.tris;
        let incidence = Incidence::new(tris, cut.geo_pos.len());
        let (mut flags, mut parent) = edge_flags(&incidence);
        let comps = self.components(&mut parent);
        progress(0.3);
        let (comp_root, merged) = self.merge_small_islands(&comps, &incidence, &flags);
        let numbering = Numbering::new(&comps, &comp_root);
        if merged > 0 {
            reflag_merged_borders(&incidence, &numbering.of_tri, &mut flags);
        }
        progress(0.4);
        let offset = if self.thickness > 0.0 {
            self.shell_offsets()
        } else {
            Vec::new()
        };
        progress(0.55);
        let (render, fragments) = self.emit(&comps, &numbering, &flags, offset);
        Assembled {
            render,
            fragments,
            islands: numbering.len() - numbering.cells_nonempty,
            islands_merged: merged,
            cells_nonempty: numbering.cells_nonempty,
        }
    }

    /// The components: with `split_islands` the roots of the same-cell forest `parent`,
    /// else one per cell; numbered in order of first triangle, with their areas and each
    /// cell's main piece.
    fn components(&self, parent: &mut [u32]) -> Components {
        let cut = self.cut;
        let tris = &cut.tris;
        let ncells = tris.iter().map(|t| t.cell + 1).max().unwrap_or(0) as usize;
        let mut of_tri = vec![0u32; tris.len()];
        let mut cell: Vec<u32> = Vec::new();
        if self.split_islands {
            let mut comp_of_root = vec![u32::MAX; tris.len()];
            for t in 0..tris.len() {
                let r = find(parent, t as u32) as usize;
                if comp_of_root[r] == u32::MAX {
                    comp_of_root[r] = cell.len() as u32;
                    cell.push(tris[t].cell);
                }
                of_tri[t] = comp_of_root[r];
            }
        } else {
            let mut comp_of_cell = vec![u32::MAX; ncells];
            for (t, tri) in tris.iter().enumerate() {
                let c = &mut comp_of_cell[tri.cell as usize];
                if *c == u32::MAX {
                    *c = cell.len() as u32;
                    cell.push(tri.cell);
                }
                of_tri[t] = *c;
            }
        }
        let mut area = vec![0.0f64; cell.len()];
        for (t, tri) in tris.iter().enumerate() {
            let [p0, p1, p2] = tri.geo.map(|g| cut.geo_pos[g as usize]);
            area[of_tri[t] as usize] += 0.5 * f64::from((p1 - p0).cross(p2 - p0).norm());
        }
        let mut main_of_cell = vec![u32::MAX; ncells];
        for c in 0..cell.len() {
            let m = &mut main_of_cell[cell[c] as usize];
            if *m == u32::MAX || area[c] > area[*m as usize] {
                *m = c as u32;
            }
        }
        Components {
            of_tri,
            cell,
            area,
            main_of_cell,
        }
    }

    /// Merges each island smaller than `min_island_area`, smallest first, into the
    /// neighbour it shares the longest crack with; the root component of every component
    /// and the number merged.
    fn merge_small_islands(
        &self,
        comps: &Components,
        incidence: &Incidence<'_>,
        flags: &[u8],
    ) -> (Vec<u32>, usize) {
        let ncomp = comps.len();
        let mut comp_parent: Vec<u32> = (0..ncomp as u32).collect();
        let mut merged = 0;
        if self.split_islands && self.min_island_area > 0.0 {
            let mut small: Vec<u32> = (0..ncomp as u32)
                .filter(|&c| {
                    !comps.is_main(c as usize) && comps.area[c as usize] < self.min_island_area
                })
                .collect();
            small.sort_by(|&x, &y| {
                comps.area[x as usize]
                    .total_cmp(&comps.area[y as usize])
                    .then(x.cmp(&y))
            });
            if !small.is_empty() {
                let mut members: Vec<Vec<u32>> = vec![Vec::new(); ncomp];
                let mut wanted = vec![false; ncomp];
                small.iter().for_each(|&c| wanted[c as usize] = true);
                for (t, &c) in comps.of_tri.iter().enumerate() {
                    if wanted[c as usize] {
                        members[c as usize].push(t as u32);
                    }
                }
                for &c in &small {
                    let own = find(&mut comp_parent, c);
                    let best = self.longest_shared_crack(
                        own,
                        &members[c as usize],
                        comps,
                        incidence,
                        flags,
                        &mut comp_parent,
                    );
                    if let Some(target) = best {
                        comp_parent[own as usize] = target;
                        merged += 1;
                    }
                }
            }
        }
        let comp_root = (0..ncomp as u32)
            .map(|c| find(&mut comp_parent, c))
            .collect();
        (comp_root, merged)
    }

    /// The (merged) component other than `own` that shares the most crack length with the
    /// triangles `members`, ties to the lowest root; `None` when they touch no other.
    fn longest_shared_crack(
        &self,
        own: u32,
        members: &[u32],
        comps: &Components,
        incidence: &Incidence<'_>,
        flags: &[u8],
        comp_parent: &mut [u32],
    ) -> Option<u32> {
        let cut = self.cut;
        // (root component, crack length shared with it), in order of first contact.
        let mut shared: Vec<(u32, f32)> = Vec::new();
        for &t in members {
            let t = t as usize;
            for k in (0..3).filter(|&k| flags[t] & (1 << (3 + k)) != 0) {
                let (a, b) = (cut.tris[t].geo[k], cut.tris[t].geo[(k + 1) % 3]);
                let len = cut.geo_pos[a as usize].dist(cut.geo_pos[b as usize]);
                for u in incidence.neighbours(t, k) {
                    let r = find(comp_parent, comps.of_tri[u as usize]);
                    if r == own {
                        continue;
                    }
                    match shared.iter_mut().find(|s| s.0 == r) {
                        Some(s) => s.1 += len,
                        None => shared.push((r, len)),
                    }
                }
            }
        }
        shared
            .iter()
            .copied()
            .max_by(|x, y| x.1.total_cmp(&y.1).then(y.0.cmp(&x.0)))
            .map(|(target, _)| target)
    }

    /// Offsets of the welded input vertices: direction = area-weighted face normal, length
    /// = the thickness, clamped to half the local radius of curvature |Δx| / |Δn| over the
    /// vertex's edges (an offset beyond the radius folds the inner surface over).
    ///
    /// Crack points interpolate the offset vectors linearly inside their source triangle, so
    /// the inner surface of each source triangle is one affine image of it: its pieces,
    /// however thin, never flip.
    fn shell_offsets(&self) -> Vec<Vec3> {
        let cut = self.cut;
        let n_orig = cut.n_orig as usize;
        let mut acc = vec![Vec3::ZERO; n_orig];
        for t in &cut.tris {
            let [a, b, c] = t.geo.map(|g| cut.geo_pos[g as usize]);
            let n = (b - a).cross(c - a);
            for &g in t.geo.iter().filter(|&&g| g < cut.n_orig) {
                acc[g as usize] += n;
            }
        }
        let dir: Vec<Vec3> = acc.into_iter().map(|n| n.unit_or_zero()).collect();
        let len = self.offset_lengths(&dir);
        dir.iter().zip(&len).map(|(&d, &l)| d * l).collect()
    }

    /// The offset length of each welded vertex with unit offset directions `dir`.
    fn offset_lengths(&self, dir: &[Vec3]) -> Vec<f32> {
        let pos = &self.cut.geo_pos;
        let mut len = vec![self.thickness; dir.len()];
        for t in &self.mesh.triangles {
            let r = t.map(|v| self.rep[v as usize] as usize);
            for k in 0..3 {
                let (a, b) = (r[k], r[(k + 1) % 3]);
                let dn = dir[a].dist(dir[b]);
                if dn > 0.0 {
                    let lim = 0.5 * pos[a].dist(pos[b]) / dn;
                    len[a] = lesser(len[a], lim);
                    len[b] = lesser(len[b], lim);
                }
            }
        }
        // Lengths may change at most half as fast as position along an edge, or neighbours
        // of a clamped vertex could still fold (two relaxation sweeps).
        for _ in 0..2 {
            for t in &self.mesh.triangles {
                let r = t.map(|v| self.rep[v as usize] as usize);
                for k in 0..3 {
                    let (a, b) = (r[k], r[(k + 1) % 3]);
                    let half = 0.5 * pos[a].dist(pos[b]);
                    len[a] = lesser(len[a], len[b] + half);
                    len[b] = lesser(len[b], len[a] + half);
                }
            }
        }
        len
    }

    /// The render mesh and the fragments, fragment by fragment in `numbering` order.
    fn emit(
        &self,
        comps: &Components,
        numbering: &Numbering,
        flags: &[u8],
        offset: Vec<Vec3>,
    ) -> (RenderMesh, Vec<Fragment>) {
        let tris = &self.cut.tris;
        let nfrag = numbering.len();
        let (start, by_frag) = group_by_fragment(&numbering.of_tri, nfrag);
        let shell = self.thickness > 0.0;
        let walls: usize = if shell {
            flags
                .iter()
                .map(|f| (f & 0b111).count_ones() as usize)
                .sum()
        } else {
            0
        };
        let mut e = Emitter::new(self, self.cut.geo_pos.len(), tris.len(), walls, shell);
        e.offset = offset;
        let mut fragments = Vec::with_capacity(nfrag);
        for f in 0..nfrag {
            let list = &by_frag[start[f] as usize..start[f + 1] as usize];
            let mut frag = e.fragment(f as u32, list, flags);
            frag.cell = comps.cell[numbering.order[f] as usize];
            frag.island = numbering.island[f];
            fragments.push(frag);
        }
        e.render.shrink_to_fit();
        (e.render, fragments)
    }

    fn corner(&self, t: &OutTri, k: usize, offset: &[Vec3]) -> Corner {
        let m = self.mesh;
        let a = t.attr[k];
        let shell = !offset.is_empty();
        let or_normal = |d: Vec3, n: Vec3| {
            if d == Vec3::ZERO {
                self.thickness * n
            } else {
                d
            }
        };
        if a < self.cut.n_orig {
            let v = a as usize;
            let d = if shell {
                or_normal(offset[t.geo[k] as usize], m.normals[v])
            } else {
                Vec3::ZERO
            };
            return Corner {
                normal: m.normals[v],
                uv: m.uvs[v],
                color: m.colors[v],
                offset: d,
            };
        }
        let src = m.triangles[t.src as usize];
        let q = src.map(|v| m.positions[v as usize]);
        let w = barycentric(self.cut.geo_pos[a as usize], q);
        let [i, j, l] = src.map(|v| v as usize);
        let normal = (m.normals[i] * w[0] + m.normals[j] * w[1] + m.normals[l] * w[2])
            .try_unit()
            .unwrap_or(m.normals[i]);
        let d = if shell {
            let [oi, oj, ol] = src.map(|v| offset[self.rep[v as usize] as usize]);
            or_normal(oi * w[0] + oj * w[1] + ol * w[2], normal)
        } else {
            Vec3::ZERO
        };
        Corner {
            normal,
            offset: d,
            uv: m.uvs[i] * w[0] + m.uvs[j] * w[1] + m.uvs[l] * w[2],
            color: m.colors[i] * w[0] + m.colors[j] * w[1] + m.colors[l] * w[2],
        }
    }
}

/// Barycentric coordinates of `p` (projected onto the plane of `q`).
fn barycentric(p: Vec3, q: [Vec3; 3]) -> [f32; 3] {
    let (e0, e1, ep) = (q[1] - q[0], q[2] - q[0], p - q[0]);
    let (d00, d01, d11) = (e0.dot(e0), e0.dot(e1), e1.dot(e1));
    let (d20, d21) = (ep.dot(e0), ep.dot(e1));
    let den = d00 * d11 - d01 * d01;
    if den <= 0.0 || !den.is_finite() {
        return [1.0 / 3.0; 3];
    }
    let v = ((d11 * d20 - d01 * d21) / den).clamp(0.0, 1.0);
    let w = ((d00 * d21 - d01 * d20) / den).clamp(0.0, 1.0 - v);
    [1.0 - v - w, v, w]
}

/// Builds the render mesh fragment by fragment.
struct Emitter<'a, 'b> {
    asm: &'b Assembly<'a>,
    render: RenderMesh,
    /// Per attribute id: (fragment, source triangle, render index) of its outer vertex.
    outer_stamp: Vec<(u32, u32, u32)>,
    /// Offset vector of each outer vertex of the current fragment.
    outer_offset: Vec<Vec3>,
    /// Offset vectors of the welded input vertices (empty without a shell).
    offset: Vec<Vec3>,
    /// Per geometric id: (fragment, local index) in the fragment's shape.
    shape_stamp: Vec<(u32, u32)>,
}

impl<'a, 'b> Emitter<'a, 'b> {
    fn new(asm: &'b Assembly<'a>, ngeo: usize, ntris: usize, walls: usize, shell: bool) -> Self {
        // Exact index count; vertices about one per outer triangle per layer (a fragment's
        // surface shares its corners: 0.94 on the teapot at 86 pieces) plus four per wall
        // quad. Three per triangle, the upper bound, reserved 2.7× what the teapot needs, and
        // in wasm reserved memory is memory: the end of `emit` trims what is left over.
        let layers = if shell { 2 } else { 1 };
        let (est_v, est_i) = (layers * ntris + 4 * walls, layers * 3 * ntris + 6 * walls);
        Self {
            asm,
            render: RenderMesh::with_capacity(est_v, est_i),
            outer_stamp: vec![(u32::MAX, 0, 0); ngeo],
            outer_offset: Vec::new(),
            offset: Vec::new(),
            shape_stamp: vec![(u32::MAX, 0); ngeo],
        }
    }

    fn fragment(&mut self, f: u32, list: &[u32], flags: &[u8]) -> Fragment {
        let asm = self.asm;
        let cut = asm.cut;
        let thickness = asm.thickness;
        let v0 = self.render.positions.len() as u32;
        let i0 = self.render.indices.len() as u32;
        self.outer_offset.clear();
        let mut shape = FragmentShape {
            vertices: Vec::with_capacity(list.len() / 2 + 8),
            triangles: Vec::with_capacity(list.len()),
        };
        let mut area = 0.0f64;
        // Outer surface.
        for &t in list {
            let tri = &cut.tris[t as usize];
            let fl = flags[t as usize];
            let p = tri.geo.map(|g| cut.geo_pos[g as usize]);
            let n2 = (p[1] - p[0]).cross(p[2] - p[0]);
            let len2 = n2.norm();
            area += 0.5 * f64::from(len2);
            let material = asm.mesh.triangle_material[tri.src as usize];
            let mut crack = [Vec3::splat(NO_CRACK); 3];
            if fl & 0b111000 != 0 {
                for k in 0..3 {
                    if fl & (1 << (3 + k)) != 0 {
                        // Edge k runs from corner k to k+1; its opposite corner is k+2.
                        let len = p[k].dist(p[(k + 1) % 3]);
                        let h = if len > 0.0 { len2 / len } else { 0.0 };
                        for (j, c) in crack.iter_mut().enumerate() {
                            c[k] = if j == (k + 2) % 3 { h } else { 0.0 };
                        }
                    }
                }
            }
            let mut idx = [0u32; 3];
            for k in 0..3 {
                let a = tri.attr[k] as usize;
                let st = self.outer_stamp[a];
                let shareable = fl & 0b111000 == 0;
                let src_key = if tri.attr[k] < cut.n_orig {
                    u32::MAX
                } else {
                    tri.src
                };
                if shareable
                    && st.0 == f
                    && st.1 == src_key
                    && self.render.material[st.2 as usize] == material
                {
                    idx[k] = st.2;
                    continue;
                }
                let c = asm.corner(tri, k, &self.offset);
                idx[k] = self.render.push(
                    p[k],
                    c.normal,
                    c.uv,
                    c.color,
                    f,
                    SurfaceKind::Outer,
                    crack[k],
                    material,
                );
                self.outer_offset.push(c.offset);
                if shareable {
                    self.outer_stamp[a] = (f, src_key, idx[k]);
                }
            }
            self.render.triangle(idx, tri.src);
            // Shape.
            let mut local = [0u32; 3];
            for k in 0..3 {
                let g = tri.geo[k] as usize;
                if self.shape_stamp[g].0 != f {
                    self.shape_stamp[g] = (f, shape.vertices.len() as u32);
                    shape.vertices.push(p[k]);
                }
                local[k] = self.shape_stamp[g].1;
            }
            shape.triangles.push(local);
        }
        let outer_end = self.render.indices.len() as u32;
        if thickness > 0.0 {
            self.shell(f, list, flags, v0, i0);
        }
        let v1 = self.render.positions.len() as u32;
        let i1 = self.render.indices.len() as u32;
        Fragment {
            shape,
            area: area as f32,
            thickness,
            cell: 0,
            island: 0,
            vertices: v0..v1,
            indices: i0..i1,
            outer_indices: Range {
                start: i0,
                end: outer_end,
            },
        }
    }

    /// Inner surface (a reversed, offset copy of the outer vertices and triangles) and side
    /// walls along the boundary edges of fragment `f`, whose outer part starts at vertex `v0`
    /// and index `i0`.
    fn shell(&mut self, f: u32, list: &[u32], flags: &[u8], v0: u32, i0: u32) {
        let cut = self.asm.cut;
        let mat = self.asm.interior_material;
        let r = &mut self.render;
        let (v0u, v1u) = (v0 as usize, r.positions.len());
        let n_outer = (v1u - v0u) as u32;
        for (i, &d) in self.outer_offset.iter().enumerate() {
            let v = v0u + i;
            r.positions.push(r.positions[v] - d);
            r.normals.push(-r.normals[v]);
        }
        r.uvs.extend_from_within(v0u..v1u);
        r.colors.extend_from_within(v0u..v1u);
        r.fragment.resize(r.positions.len(), f);
        r.kind.resize(r.positions.len(), SurfaceKind::Inner);
        r.crack.resize(r.positions.len(), Vec3::splat(NO_CRACK));
        r.material.resize(r.positions.len(), mat);
        let (i0u, i1u) = (i0 as usize, r.indices.len());
        for k in (i0u..i1u).step_by(3) {
            let [a, b, c] = [r.indices[k], r.indices[k + 1], r.indices[k + 2]];
            r.indices
                .extend_from_slice(&[a + n_outer, c + n_outer, b + n_outer]);
            r.triangle_source.push(r.triangle_source[k / 3]);
        }
        // Side walls: quad (a, a′, b′, b) per boundary edge a → b.
        for (j, &t) in list.iter().enumerate() {
            let fl = flags[t as usize];
            if fl & 0b111 == 0 {
                continue;
            }
            let src = cut.tris[t as usize].src;
            let base = i0u + 3 * j;
            for k in (0..3).filter(|&k| fl & (1 << k) != 0) {
                let (ia, ib) = (r.indices[base + k], r.indices[base + (k + 1) % 3]);
                let (ia2, ib2) = (ia + n_outer, ib + n_outer);
                let q = [ia, ib, ib2, ia2].map(|i| r.positions[i as usize]);
                let c1 = (q[3] - q[0]).cross(q[2] - q[0]); // (a, a′, b′)
                let c2 = (q[2] - q[0]).cross(q[1] - q[0]); // (a, b′, b)
                let Some(n) = (c1 + c2).try_unit() else {
                    continue;
                };
                let attr = [ia, ib, ib, ia].map(|v| (r.uvs[v as usize], r.colors[v as usize]));
                let side = Vec3::splat(NO_CRACK);
                if c1.dot(n) > 0.0 && c2.dot(n) > 0.0 {
                    // A flat enough quad: four shared vertices.
                    let first = r.positions.len() as u32;
                    for (i, &(uv, color)) in attr.iter().enumerate() {
                        r.push(q[i], n, uv, color, f, SurfaceKind::Side, side, mat);
                    }
                    r.triangle([first, first + 3, first + 2], src);
                    r.triangle([first, first + 2, first + 1], src);
                } else {
                    // Twisted (strongly varying offsets): each triangle with its own normal.
                    for (c, corners) in [(c1, [0, 3, 2]), (c2, [0, 2, 1])] {
                        let Some(n) = c.try_unit() else { continue };
                        let first = r.positions.len() as u32;
                        for i in corners {
                            let (uv, color) = attr[i];
                            r.push(q[i], n, uv, color, f, SurfaceKind::Side, side, mat);
                        }
                        r.triangle([first, first + 1, first + 2], src);
                    }
                }
            }
        }
    }
}
