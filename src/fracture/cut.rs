//! Cutting the surface along the restricted Voronoi diagram of the seeds.
//!
//! ```text
//! cell(x)        = argminₖ |x − sₖ|                       (3-d Euclidean, restricted to the surface)
//! bisector A|B   f(x) = (x − (s_lo + s_hi)/2) · (s_hi − s_lo),   lo = min(A, B), hi = max(A, B)
//!                x is on lo's side ⇔ f(x) ≤ 0
//! piece(T, A)    = T ∩ { x : x on A's side of A|X for every other candidate X }
//! ```
//!
//! Cells are convex, so a triangle whose three corners lie in one cell lies in it entirely and
//! is kept whole (most triangles). Any other triangle is clipped against the half-spaces of each
//! candidate seed (Sutherland–Hodgman), which makes cracks straight lines across triangles.
//! The cells meeting a triangle are found breadth-first from its corners' cells: the pieces
//! tile the triangle, so each owner borders an owner already found, across one of its crack
//! edges. Piece A is clipped by the seeds X nearest to A first, stopping once
//! |s_X − s_A| > 2 max_{x ∈ piece} |x − s_A| (no farther seed can reach the piece).
//!
//! Consistency between neighbouring triangles comes from symbolic vertices: a crack point on a
//! mesh edge is keyed by (edge, seed pair) and computed from the whole edge in a canonical
//! order, so both triangles of the edge produce the same vertex, bit for bit; a point inside a
//! triangle is keyed by (triangle, three seeds). Mesh corners are classified by their own
//! nearest seed, never re-tested, so a triangle kept whole and its split neighbour agree.

use glam::{DVec3, Vec3};

use super::hash::FxHashMap;
use super::kdtree::KdTree;

/// One triangle of a fragment's outer surface.
#[derive(Clone, Copy, Debug)]
pub struct OutTri {
    /// Geometric vertex ids (welded): `< n_orig` an original vertex's representative,
    /// otherwise a crack point.
    pub geo: [u32; 3],
    /// Attribute source per corner: `< n_orig` an original vertex (its own attributes),
    /// otherwise the crack point `geo`, interpolated inside `src`.
    pub attr: [u32; 3],
    /// Source triangle in the input mesh.
    pub src: u32,
    /// Cell (seed or part) it belongs to.
    pub cell: u32,
}

/// The cut surface.
pub struct Cut {
    /// Positions of the geometric vertices (the first `n_orig` are the input positions).
    pub geo_pos: Vec<Vec3>,
    pub n_orig: u32,
    pub tris: Vec<OutTri>,
    /// Input triangles that were split between cells.
    pub triangles_split: usize,
    /// Output slivers dropped (area below the epsilon).
    pub slivers_dropped: usize,
    /// Their total area (m²).
    pub sliver_area: f64,
}

/// What an edge of a clip polygon lies on.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum Support {
    /// An edge of the input triangle (representatives, sorted).
    Edge(u32, u32),
    /// The bisector between the polygon's cell and this seed.
    Plane(u32),
}

#[derive(Clone, Copy, Debug)]
struct PolyVert {
    pos: DVec3,
    /// Corner index 0..3 of the source triangle, or `3 + crack point id`.
    id: u32,
    /// Support of the edge from this vertex to the next.
    next: Support,
}

/// The canonical bisector function f of seeds `a` and `b` (symmetric in `a`, `b`).
#[inline]
fn bisector(seeds: &[DVec3], a: u32, b: u32, x: DVec3) -> f64 {
    let (lo, hi) = if a < b { (a, b) } else { (b, a) };
    let (sl, sh) = (seeds[lo as usize], seeds[hi as usize]);
    (x - 0.5 * (sl + sh)).dot(sh - sl)
}

/// Whether `x` (with value `f` of the canonical A|X bisector) is on A's side.
#[inline]
fn on_a_side(a: u32, x: u32, f: f64) -> bool {
    if a < x {
        f <= 0.0
    } else {
        f > 0.0
    }
}

pub struct Cutter<'a> {
    pub positions: &'a [Vec3],
    pub rep: &'a [u32],
    pub seeds: &'a [Vec3],
    pub tree: &'a KdTree,
    /// Nearest seed and squared distance per representative vertex.
    pub cell: &'a [(u32, f32)],
    /// Output triangles with twice their area below this are dropped (m²).
    pub min_double_area: f64,
}

impl Cutter<'_> {
    /// Cuts the triangles `tris` (indices into `positions`; `src[i]` their input index).
    pub fn run(&self, tris: &[[u32; 3]], src: &[u32]) -> Cut {
        let n_orig = self.positions.len() as u32;
        let seeds64: Vec<DVec3> = self.seeds.iter().map(|s| s.as_dvec3()).collect();
        let mut out = Cut {
            geo_pos: self.positions.to_vec(),
            n_orig,
            tris: Vec::with_capacity(tris.len() + tris.len() / 4),
            triangles_split: 0,
            slivers_dropped: 0,
            sliver_area: 0.0,
        };
        let mut keys: FxHashMap<[u32; 5], u32> = FxHashMap::default();
        let mut scratch = Scratch::default();
        for (&t, &s) in tris.iter().zip(src) {
            let r = t.map(|v| self.rep[v as usize]);
            let c = r.map(|v| self.cell[v as usize].0);
            if c[0] == c[1] && c[1] == c[2] {
                out.tris.push(OutTri {
                    geo: r,
                    attr: t,
                    src: s,
                    cell: c[0],
                });
                continue;
            }
            out.triangles_split += 1;
            self.split(t, r, s, &seeds64, &mut keys, &mut scratch, &mut out);
        }
        out
    }

    #[allow(clippy::too_many_arguments)]
    fn split(
        &self,
        t: [u32; 3],
        r: [u32; 3],
        src: u32,
        seeds: &[DVec3],
        keys: &mut FxHashMap<[u32; 5], u32>,
        sc: &mut Scratch,
        out: &mut Cut,
    ) {
        let p = r.map(|v| self.positions[v as usize]);
        let corner_cells = r.map(|v| self.cell[v as usize].0);
        let pos64 = p.map(|q| q.as_dvec3());
        let edge_support = |k: usize| {
            let (a, b) = (r[k], r[(k + 1) % 3]);
            Support::Edge(a.min(b), a.max(b))
        };
        // Breadth-first over the cells meeting the triangle, starting from the corners' cells:
        // the pieces tile the triangle, so every owner borders an owner already found.
        sc.owners.clear();
        for c in corner_cells {
            if !sc.owners.contains(&c) {
                sc.owners.push(c);
            }
        }
        let mut next_owner = 0;
        while next_owner < sc.owners.len() {
            let a = sc.owners[next_owner];
            next_owner += 1;
            let sa = seeds[a as usize];
            // Only seeds within twice the farthest corner's distance can cut A's piece.
            let reach = pos64
                .iter()
                .map(|q| q.distance_squared(sa))
                .fold(0.0, f64::max);
            sc.cands.clear();
            let r_query = (2.0 * reach.sqrt() * (1.0 + 1e-6)) as f32;
            self.tree
                .within(self.seeds[a as usize], r_query, &mut sc.cands);
            sc.order.clear();
            for &x in &sc.cands {
                if x != a {
                    sc.order.push((seeds[x as usize].distance_squared(sa), x));
                }
            }
            sc.order
                .sort_unstable_by(|u, v| u.0.total_cmp(&v.0).then(u.1.cmp(&v.1)));
            sc.poly.clear();
            for k in 0..3 {
                sc.poly.push(PolyVert {
                    pos: pos64[k],
                    id: k as u32,
                    next: edge_support(k),
                });
            }
            for oi in 0..sc.order.len() {
                let (d2, x) = sc.order[oi];
                let reach = sc
                    .poly
                    .iter()
                    .map(|v| v.pos.distance_squared(sa))
                    .fold(0.0, f64::max);
                if d2 > 4.0 * reach * (1.0 + 1e-9) {
                    break;
                }
                self.clip(a, x, src, &corner_cells, seeds, keys, sc, out);
                if sc.poly.len() < 3 {
                    break;
                }
            }
            if sc.poly.len() >= 3 {
                for i in 0..sc.poly.len() {
                    if let Support::Plane(x) = sc.poly[i].next {
                        if !sc.owners.contains(&x) {
                            sc.owners.push(x);
                        }
                    }
                }
                self.emit(a, t, r, src, sc, out);
            }
        }
    }

    /// Clips `sc.poly` (cell `a`) to A's side of the A|X bisector.
    #[allow(clippy::too_many_arguments)]
    fn clip(
        &self,
        a: u32,
        x: u32,
        src: u32,
        corner_cells: &[u32; 3],
        seeds: &[DVec3],
        keys: &mut FxHashMap<[u32; 5], u32>,
        sc: &mut Scratch,
        out: &mut Cut,
    ) {
        sc.side.clear();
        for v in &sc.poly {
            let f = bisector(seeds, a, x, v.pos);
            let inside = if v.id < 3 {
                let c = corner_cells[v.id as usize];
                if c == a {
                    true
                } else if c == x {
                    false
                } else {
                    on_a_side(a, x, f)
                }
            } else {
                on_a_side(a, x, f)
            };
            sc.side.push((inside, f));
        }
        if sc.side.iter().all(|s| s.0) {
            return;
        }
        sc.next.clear();
        let n = sc.poly.len();
        for i in 0..n {
            let (u, w) = (sc.poly[i], sc.poly[(i + 1) % n]);
            let ((iu, fu), (iw, fw)) = (sc.side[i], sc.side[(i + 1) % n]);
            if iu {
                sc.next.push(u);
            }
            if iu != iw {
                let (key, pos) = match u.next {
                    Support::Edge(e0, e1) => {
                        let (lo, hi) = (a.min(x), a.max(x));
                        let q0 = self.positions[e0 as usize].as_dvec3();
                        let q1 = self.positions[e1 as usize].as_dvec3();
                        let f0 = bisector(seeds, lo, hi, q0);
                        let f1 = bisector(seeds, lo, hi, q1);
                        let den = f0 - f1;
                        let s = if den != 0.0 {
                            (f0 / den).clamp(0.0, 1.0)
                        } else {
                            0.5
                        };
                        ([0, e0, e1, lo, hi], q0 + s * (q1 - q0))
                    }
                    Support::Plane(y) => {
                        let mut k = [a, x, y];
                        k.sort_unstable();
                        let den = fu - fw;
                        let s = if den != 0.0 {
                            (fu / den).clamp(0.0, 1.0)
                        } else {
                            0.5
                        };
                        ([1, src, k[0], k[1], k[2]], u.pos + s * (w.pos - u.pos))
                    }
                };
                let geo_pos = &mut out.geo_pos;
                let id = *keys.entry(key).or_insert_with(|| {
                    geo_pos.push(pos.as_vec3());
                    (geo_pos.len() - 1) as u32
                });
                let stored = out.geo_pos[id as usize].as_dvec3();
                let next = if iu { Support::Plane(x) } else { u.next };
                sc.next.push(PolyVert {
                    pos: stored,
                    id: 3 + id,
                    next,
                });
            }
        }
        std::mem::swap(&mut sc.poly, &mut sc.next);
    }

    /// Fans the finished polygon of cell `a` into output triangles.
    fn emit(&self, a: u32, t: [u32; 3], r: [u32; 3], src: u32, sc: &mut Scratch, out: &mut Cut) {
        sc.ids.clear();
        for v in &sc.poly {
            let (geo, attr) = if v.id < 3 {
                (r[v.id as usize], t[v.id as usize])
            } else {
                (v.id - 3, v.id - 3)
            };
            if sc.ids.last().is_some_and(|l: &(u32, u32)| l.0 == geo) {
                continue;
            }
            sc.ids.push((geo, attr));
        }
        while sc.ids.len() > 1 && sc.ids.first().map(|f| f.0) == sc.ids.last().map(|l| l.0) {
            sc.ids.pop();
        }
        for k in 1..sc.ids.len().saturating_sub(1) {
            let tri = [sc.ids[0], sc.ids[k], sc.ids[k + 1]];
            let q = tri.map(|v| out.geo_pos[v.0 as usize].as_dvec3());
            let a2 = (q[1] - q[0]).cross(q[2] - q[0]).length_squared();
            if a2 <= self.min_double_area * self.min_double_area || !a2.is_finite() {
                out.slivers_dropped += 1;
                out.sliver_area += 0.5 * a2.sqrt();
                continue;
            }
            out.tris.push(OutTri {
                geo: tri.map(|v| v.0),
                attr: tri.map(|v| v.1),
                src,
                cell: a,
            });
        }
    }
}

#[derive(Default)]
struct Scratch {
    cands: Vec<u32>,
    owners: Vec<u32>,
    order: Vec<(f64, u32)>,
    poly: Vec<PolyVert>,
    next: Vec<PolyVert>,
    side: Vec<(bool, f64)>,
    ids: Vec<(u32, u32)>,
}
