//! From cut triangles to fragments: islands, crack edges, shells, the render mesh.
//!
//! ```text
//! islands      union-find over outer triangles sharing a welded edge inside one cell
//! fragment     one per connected component, ordered by (cell, first triangle)
//! boundary     an edge no other triangle of the same fragment shares
//! crack edge   a boundary edge that some triangle of another fragment shares
//! inner        outer vertex p ↦ p − t · n̂(p), n̂ = area-weighted normal of the welded vertex
//! side wall    per boundary edge a→b: quad (a, a′, b′, b), facing away from the fragment
//! ```

use std::ops::Range;

use glam::{Vec2, Vec3, Vec4};

use super::cut::{Cut, OutTri};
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
}

pub struct Assembled {
    pub render: RenderMesh,
    pub fragments: Vec<Fragment>,
    pub islands: usize,
    pub islands_merged: usize,
    pub cells_nonempty: usize,
}

fn find(parent: &mut [u32], mut x: u32) -> u32 {
    while parent[x as usize] != x {
        let p = parent[parent[x as usize] as usize];
        parent[x as usize] = p;
        x = p;
    }
    x
}

/// Corner attributes of an outer triangle.
struct Corner {
    normal: Vec3,
    uv: Vec2,
    color: Vec4,
}

impl Assembly<'_> {
    pub fn run(&self) -> Assembled {
        let cut = self.cut;
        let tris = &cut.tris;
        let ngeo = cut.geo_pos.len();
        // Incidence: geometric vertex → triangles.
        let mut inc_start = vec![0u32; ngeo + 1];
        for t in tris {
            for &g in &t.geo {
                inc_start[g as usize + 1] += 1;
            }
        }
        for k in 0..ngeo {
            inc_start[k + 1] += inc_start[k];
        }
        let mut fill = inc_start.clone();
        let mut inc = vec![0u32; tris.len() * 3];
        for (i, t) in tris.iter().enumerate() {
            for &g in &t.geo {
                inc[fill[g as usize] as usize] = i as u32;
                fill[g as usize] += 1;
            }
        }
        drop(fill);
        let neighbours = |t: usize, k: usize| {
            let (a, b) = (tris[t].geo[k], tris[t].geo[(k + 1) % 3]);
            inc[inc_start[a as usize] as usize..inc_start[a as usize + 1] as usize]
                .iter()
                .copied()
                .filter(move |&u| u as usize != t && tris[u as usize].geo.contains(&b))
        };

        // Edge flags: bit k boundary edge k, bit 3 + k crack edge k. A neighbour in the same
        // cell is in the same fragment (fragments are the cells' edge-connected components),
        // so one pass over the edges serves both the flags and the components.
        let ncells = tris.iter().map(|t| t.cell + 1).max().unwrap_or(0) as usize;
        let mut comp_of_tri = vec![0u32; tris.len()];
        let mut comp_cell: Vec<u32> = Vec::new();
        let mut parent: Vec<u32> = (0..tris.len() as u32).collect();
        let mut flags = vec![0u8; tris.len()];
        for t in 0..tris.len() {
            let mut fl = 0u8;
            for k in 0..3 {
                let (mut same, mut other) = (false, false);
                for u in neighbours(t, k) {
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

        // Components.
        if self.split_islands {
            let mut comp_of_root = vec![u32::MAX; tris.len()];
            for t in 0..tris.len() {
                let r = find(&mut parent, t as u32) as usize;
                if comp_of_root[r] == u32::MAX {
                    comp_of_root[r] = comp_cell.len() as u32;
                    comp_cell.push(tris[t].cell);
                }
                comp_of_tri[t] = comp_of_root[r];
            }
        } else {
            let mut comp_of_cell = vec![u32::MAX; ncells];
            for (t, tri) in tris.iter().enumerate() {
                let c = &mut comp_of_cell[tri.cell as usize];
                if *c == u32::MAX {
                    *c = comp_cell.len() as u32;
                    comp_cell.push(tri.cell);
                }
                comp_of_tri[t] = *c;
            }
        }
        // Component areas; each cell's largest component is its main piece.
        let ncomp = comp_cell.len();
        let mut comp_area = vec![0.0f64; ncomp];
        for (t, tri) in tris.iter().enumerate() {
            let [p0, p1, p2] = tri.geo.map(|g| cut.geo_pos[g as usize]);
            comp_area[comp_of_tri[t] as usize] +=
                0.5 * f64::from((p1 - p0).cross(p2 - p0).length());
        }
        let mut main_of_cell = vec![u32::MAX; ncells];
        for c in 0..ncomp {
            let m = &mut main_of_cell[comp_cell[c] as usize];
            if *m == u32::MAX || comp_area[c] > comp_area[*m as usize] {
                *m = c as u32;
            }
        }
        let is_main = |c: usize| main_of_cell[comp_cell[c] as usize] == c as u32;

        // Small islands merge into the neighbour they share the longest crack with.
        let mut comp_parent: Vec<u32> = (0..ncomp as u32).collect();
        let mut merged = 0;
        if self.split_islands && self.min_island_area > 0.0 {
            let mut small: Vec<u32> = (0..ncomp as u32)
                .filter(|&c| !is_main(c as usize) && comp_area[c as usize] < self.min_island_area)
                .collect();
            small.sort_by(|&x, &y| {
                comp_area[x as usize]
                    .total_cmp(&comp_area[y as usize])
                    .then(x.cmp(&y))
            });
            if !small.is_empty() {
                let mut members: Vec<Vec<u32>> = vec![Vec::new(); ncomp];
                for &c in &small {
                    members[c as usize] = Vec::new();
                }
                let mut wanted = vec![false; ncomp];
                small.iter().for_each(|&c| wanted[c as usize] = true);
                for (t, &c) in comp_of_tri.iter().enumerate() {
                    if wanted[c as usize] {
                        members[c as usize].push(t as u32);
                    }
                }
                let mut shared: Vec<(u32, f32)> = Vec::new();
                for &c in &small {
                    let own = find(&mut comp_parent, c);
                    shared.clear();
                    for &t in &members[c as usize] {
                        let t = t as usize;
                        for k in (0..3).filter(|&k| flags[t] & (1 << (3 + k)) != 0) {
                            let (a, b) = (tris[t].geo[k], tris[t].geo[(k + 1) % 3]);
                            let len = cut.geo_pos[a as usize].distance(cut.geo_pos[b as usize]);
                            for u in neighbours(t, k) {
                                let r = find(&mut comp_parent, comp_of_tri[u as usize]);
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
                    let best = shared
                        .iter()
                        .copied()
                        .max_by(|x, y| x.1.total_cmp(&y.1).then(y.0.cmp(&x.0)));
                    if let Some((target, _)) = best {
                        comp_parent[own as usize] = target;
                        merged += 1;
                    }
                }
            }
        }
        let comp_root: Vec<u32> = (0..ncomp as u32)
            .map(|c| find(&mut comp_parent, c))
            .collect();

        // Fragments: surviving components ordered by (cell, main piece first, first appearance).
        let mut order: Vec<u32> = (0..ncomp as u32)
            .filter(|&c| comp_root[c as usize] == c)
            .collect();
        order.sort_by_key(|&c| (comp_cell[c as usize], !is_main(c as usize), c));
        let mut frag_of_comp = vec![0u32; ncomp];
        let mut island_of_frag = Vec::with_capacity(order.len());
        let mut cells_nonempty = 0;
        for (f, &c) in order.iter().enumerate() {
            frag_of_comp[c as usize] = f as u32;
            let first = f == 0 || comp_cell[order[f - 1] as usize] != comp_cell[c as usize];
            if first {
                cells_nonempty += 1;
                island_of_frag.push(0);
            } else {
                island_of_frag.push(island_of_frag[f - 1] + 1);
            }
        }
        let nfrag = order.len();
        let frag: Vec<u32> = comp_of_tri
            .iter()
            .map(|&c| frag_of_comp[comp_root[c as usize] as usize])
            .collect();
        if merged > 0 {
            // Borders between a merged island and its new fragment are no longer cracks.
            for t in 0..tris.len() {
                if flags[t] == 0 {
                    continue;
                }
                let mut fl = 0u8;
                for k in 0..3 {
                    let (mut same, mut other) = (false, false);
                    for u in neighbours(t, k) {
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

        // Offset directions of the welded vertices.
        let offset: Vec<Vec3> = if self.thickness > 0.0 {
            let mut acc = vec![Vec3::ZERO; ngeo];
            for t in tris {
                let [a, b, c] = t.geo.map(|g| cut.geo_pos[g as usize]);
                let n = (b - a).cross(c - a);
                for &g in &t.geo {
                    acc[g as usize] += n;
                }
            }
            acc.into_iter().map(|n| n.normalize_or_zero()).collect()
        } else {
            Vec::new()
        };

        // Triangles grouped by fragment, input order kept.
        let mut fstart = vec![0u32; nfrag + 1];
        for &f in &frag {
            fstart[f as usize + 1] += 1;
        }
        for k in 0..nfrag {
            fstart[k + 1] += fstart[k];
        }
        let mut fill = fstart.clone();
        let mut by_frag = vec![0u32; tris.len()];
        for (t, &f) in frag.iter().enumerate() {
            by_frag[fill[f as usize] as usize] = t as u32;
            fill[f as usize] += 1;
        }

        let mut e = Emitter::new(self, ngeo, tris.len(), self.thickness > 0.0);
        let mut fragments = Vec::with_capacity(nfrag);
        for f in 0..nfrag {
            let list = &by_frag[fstart[f] as usize..fstart[f + 1] as usize];
            let cell = tris[list[0] as usize].cell;
            let mut frag = e.fragment(f as u32, list, &flags, &offset);
            frag.cell = cell;
            frag.island = island_of_frag[f];
            fragments.push(frag);
        }
        Assembled {
            render: e.render,
            fragments,
            islands: nfrag - cells_nonempty,
            islands_merged: merged,
            cells_nonempty,
        }
    }

    fn corner(&self, t: &OutTri, k: usize) -> Corner {
        let m = self.mesh;
        let a = t.attr[k];
        if a < self.cut.n_orig {
            let v = a as usize;
            return Corner {
                normal: m.normals[v],
                uv: m.uvs[v],
                color: m.colors[v],
            };
        }
        let src = m.triangles[t.src as usize];
        let q = src.map(|v| m.positions[v as usize]);
        let w = barycentric(self.cut.geo_pos[a as usize], q);
        let [i, j, l] = src.map(|v| v as usize);
        Corner {
            normal: (m.normals[i] * w[0] + m.normals[j] * w[1] + m.normals[l] * w[2])
                .try_normalize()
                .unwrap_or(m.normals[i]),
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
    /// Geometric id of each outer vertex of the current fragment.
    outer_geo: Vec<u32>,
    /// Per geometric id: (fragment, local index) in the fragment's shape.
    shape_stamp: Vec<(u32, u32)>,
}

impl<'a, 'b> Emitter<'a, 'b> {
    fn new(asm: &'b Assembly<'a>, ngeo: usize, ntris: usize, shell: bool) -> Self {
        // Typical sizes: about 0.6 outer vertices per triangle plus three per crack triangle,
        // doubled by the inner surface, plus the walls.
        let (est_v, est_i) = if shell {
            (3 * ntris, 7 * ntris)
        } else {
            (ntris, 3 * ntris)
        };
        Self {
            asm,
            render: RenderMesh::with_capacity(est_v, est_i),
            outer_stamp: vec![(u32::MAX, 0, 0); ngeo],
            outer_geo: Vec::new(),
            shape_stamp: vec![(u32::MAX, 0); ngeo],
        }
    }

    fn fragment(&mut self, f: u32, list: &[u32], flags: &[u8], offset: &[Vec3]) -> Fragment {
        let asm = self.asm;
        let cut = asm.cut;
        let thickness = asm.thickness;
        let v0 = self.render.positions.len() as u32;
        let i0 = self.render.indices.len() as u32;
        self.outer_geo.clear();
        let mut shape = FragmentShape::default();
        let mut area = 0.0f64;
        // Outer surface.
        for &t in list {
            let tri = &cut.tris[t as usize];
            let fl = flags[t as usize];
            let p = tri.geo.map(|g| cut.geo_pos[g as usize]);
            let n2 = (p[1] - p[0]).cross(p[2] - p[0]);
            let len2 = n2.length();
            area += 0.5 * f64::from(len2);
            let material = asm.mesh.triangle_material[tri.src as usize];
            let mut crack = [Vec3::splat(NO_CRACK); 3];
            if fl & 0b111000 != 0 {
                for k in 0..3 {
                    if fl & (1 << (3 + k)) != 0 {
                        // Edge k runs from corner k to k+1; its opposite corner is k+2.
                        let len = p[k].distance(p[(k + 1) % 3]);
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
                let c = asm.corner(tri, k);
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
                self.outer_geo.push(tri.geo[k]);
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
            self.shell(f, list, flags, offset, v0, i0);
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
    fn shell(&mut self, f: u32, list: &[u32], flags: &[u8], offset: &[Vec3], v0: u32, i0: u32) {
        let cut = self.asm.cut;
        let thickness = self.asm.thickness;
        let mat = self.asm.interior_material;
        let r = &mut self.render;
        let (v0u, v1u) = (v0 as usize, r.positions.len());
        let n_outer = (v1u - v0u) as u32;
        for (i, &g) in self.outer_geo.iter().enumerate() {
            let v = v0u + i;
            let n = offset[g as usize];
            let n = if n == Vec3::ZERO { r.normals[v] } else { n };
            r.positions.push(cut.geo_pos[g as usize] - thickness * n);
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
                let n = (q[3] - q[0]).cross(q[2] - q[0]) + (q[2] - q[0]).cross(q[1] - q[0]);
                let Some(n) = n.try_normalize() else { continue };
                let first = r.positions.len() as u32;
                for (i, &v) in [ia, ib, ib, ia].iter().enumerate() {
                    let (uv, color) = (r.uvs[v as usize], r.colors[v as usize]);
                    r.push(
                        q[i],
                        n,
                        uv,
                        color,
                        f,
                        SurfaceKind::Side,
                        Vec3::splat(NO_CRACK),
                        mat,
                    );
                }
                r.triangle([first, first + 3, first + 2], src);
                r.triangle([first, first + 2, first + 1], src);
            }
        }
    }
}
