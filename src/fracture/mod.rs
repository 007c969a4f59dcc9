//! Cutting a mesh into fragments (docs/method.md §4, Step 1: the object arrives already broken).
//!
//! Works on any triangle soup: open, non-manifold, concave, several disjoint parts.
//!
//! ```text
//! 1. weld        vertices within 1e-6 × diagonal share one geometric identity (seams)
//! 2. seeds       N points spread evenly over the area: area-weighted candidates, then
//!                farthest-point selection, denser near the blast point if asked     (seeds.rs)
//! 3. cells       every surface point belongs to its nearest seed (3-d Voronoi diagram
//!                restricted to the surface); triangles spanning several cells are clipped
//!                along the bisector planes, so cracks are straight across triangles   (cut.rs)
//! 4. islands     connected pieces of one cell (Euclidean cells can reach across a gap to
//!                another sheet of the surface) become separate fragments         (assemble.rs)
//! 5. shells      with thickness t > 0 each fragment gets an inner surface offset by −t along
//!                the welded vertex normals (reversed winding) and side walls along all its
//!                boundary edges (crack edges and the mesh's own open border): shards of a thin
//!                shell look solid. The offset is clamped to half the local radius of
//!                curvature, so the inner surface folds only where the tessellation's normals
//!                turn faster than that (the teapot's spout lip at 5 mm: 0.4 % of the inner
//!                triangles). Closed meshes are treated the same way (no solid-cell capping).
//! ```
//!
//! Alternatively ([`FractureParams::use_parts`]) each source part (`Mesh::triangle_part`, one
//! per mesh node) becomes one fragment as it is, the paper's situation.
//!
//! Everything is deterministic: the same mesh and parameters give the same bits (a
//! self-contained SplitMix64 generator, only IEEE-exact operations decide the topology, and no
//! hash-map iteration order is ever observed).

mod assemble;
mod cut;
mod error;
mod hash;
mod islands;
mod kdtree;
mod seeds;
mod weld;
mod whole;

pub use error::FractureError;

use crate::math::Length;
use std::ops::Range;

use glam::{Vec2, Vec3, Vec4};

use crate::model::{Aabb, Material, Mesh};
use crate::sim::FragmentShape;

pub use whole::whole;

/// Most pieces one call may ask for.
pub const MAX_PIECES: u32 = 100_000;
/// Most pieces per (non-degenerate) input triangle: beyond this the cells would be far finer
/// than the tessellation, which is never what a caller wants and only costs time.
pub const MAX_PIECES_PER_TRIANGLE: u32 = 64;
/// Triangles (input or output) with area below this × (bounding-box diagonal)² are degenerate:
/// input ones are dropped and counted, output slivers dropped and their area reported.
pub const DEGENERATE_AREA_REL: f64 = 1e-12;
/// Crack attribute value meaning "this edge is no crack" (metres; far beyond any line width).
pub const NO_CRACK: f32 = 1.0e6;
/// Vertices closer than this × diagonal are welded.
const WELD_REL: f32 = 1e-6;

/// Parameters of [`fracture`]; validated once, at the call.
#[derive(Clone, Debug, PartialEq)]
pub struct FractureParams {
    /// Number of cells to cut the surface into, 1..=[`MAX_PIECES`] and at most
    /// [`MAX_PIECES_PER_TRIANGLE`] × triangles. Default: 86 (the paper's teapot).
    /// The result may hold more fragments (islands) — see [`FractureReport`].
    pub pieces: u32,
    /// Seed of the random seed placement. Default: 1.
    pub seed: u64,
    /// Shell thickness of the shards (m), ≥ 0; 0 gives bare surface pieces without inner
    /// surfaces or side walls. The inner surface is drawn thinner where the surface curves
    /// tighter than 2 × this; the simulation's mass uses the nominal value. Default: 0.005 (a 5 mm wall, teapot scale).
    pub thickness: f32,
    /// Blast point (world, m) and density bias strength s ≥ 0: the seed density is
    /// ρ = (1 + s) / (1 + s·d/R) at distance d from the point (R: bounding-sphere radius), so
    /// fragments near the blast are up to (1 + s)× smaller in area. Default: `None` (uniform).
    pub focus: Option<(Vec3, f32)>,
    /// One fragment per source part (`Mesh::triangle_part`) instead of cutting; `pieces`,
    /// `seed` and `focus` are then ignored and parts are never split into islands.
    /// Default: false.
    pub use_parts: bool,
    /// Islands (pieces of a cell other than its largest) smaller than this fraction of the
    /// mean cell area (mesh area / `pieces`) merge into the neighbouring fragment they share
    /// the longest crack with, instead of flying as specks; 0 keeps every island. An island
    /// touching no other fragment is always kept. Default: 0.25.
    pub min_island: f32,
}

impl Default for FractureParams {
    fn default() -> Self {
        Self {
            pieces: 86,
            seed: 1,
            thickness: 0.005,
            focus: None,
            use_parts: false,
            min_island: 0.25,
        }
    }
}

impl std::error::Error for FractureError {}

/// Which surface of a shard a vertex belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum SurfaceKind {
    /// The original surface of the model (source material).
    Outer = 0,
    /// The offset inner surface of a thick shell (interior material).
    Inner = 1,
    /// A wall along the fragment's border, joining outer and inner (interior material).
    Side = 2,
}

/// All fragments in one static, indexed vertex buffer (structure of arrays, rest pose, world
/// space, metres). Every per-vertex array has the same length; triangles are counter-clockwise
/// seen from outside the shard.
///
/// **Crack lines.** `crack[v]` holds, per corner of the vertex's triangle, the distance (m) to
/// that triangle's edge k (corner k → corner k+1) when edge k is a crack (a border shared with
/// another fragment), or [`NO_CRACK`] otherwise. Linearly interpolated across the triangle it
/// is the exact in-plane distance to each crack edge, so a fragment shader draws the cracks of
/// an intact object with
/// `let d = min(c.x, min(c.y, c.z)); if d < line_width_m { colour = crack_colour; }`
/// (or with a pixel width via `d / fwidth(d)`). Each side of a crack draws its half of the line.
/// Triangles with a crack edge have vertices of their own; the others share vertices.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderMesh {
    /// Rest-pose positions (world, m).
    pub positions: Vec<Vec3>,
    /// Unit shading normals (inner faces: reversed; side walls: flat).
    pub normals: Vec<Vec3>,
    /// Texture coordinates, interpolated from the input (inner and side faces reuse the outer
    /// surface's, so a texture continues onto the break).
    pub uvs: Vec<Vec2>,
    /// Linear RGBA vertex colours.
    pub colors: Vec<Vec4>,
    /// Fragment index of each vertex (selects the fragment's transform in the vertex shader).
    pub fragment: Vec<u32>,
    /// Outer, inner or side surface (`repr(u8)`: 0, 1, 2).
    pub kind: Vec<SurfaceKind>,
    /// Distances to crack edges (m), see the type docs.
    pub crack: Vec<Vec3>,
    /// Index into [`Fractured::materials`].
    pub material: Vec<u32>,
    /// Triangle list, three indices per triangle.
    pub indices: Vec<u32>,
    /// Per triangle (`indices.len() / 3`): the input triangle it comes from.
    pub triangle_source: Vec<u32>,
}

impl RenderMesh {
    fn with_capacity(vertices: usize, indices: usize) -> Self {
        Self {
            positions: Vec::with_capacity(vertices),
            normals: Vec::with_capacity(vertices),
            uvs: Vec::with_capacity(vertices),
            colors: Vec::with_capacity(vertices),
            fragment: Vec::with_capacity(vertices),
            kind: Vec::with_capacity(vertices),
            crack: Vec::with_capacity(vertices),
            material: Vec::with_capacity(vertices),
            indices: Vec::with_capacity(indices),
            triangle_source: Vec::with_capacity(indices / 3),
        }
    }

    /// Gives back the capacity reserved beyond what was used.
    fn shrink_to_fit(&mut self) {
        self.positions.shrink_to_fit();
        self.normals.shrink_to_fit();
        self.uvs.shrink_to_fit();
        self.colors.shrink_to_fit();
        self.fragment.shrink_to_fit();
        self.kind.shrink_to_fit();
        self.crack.shrink_to_fit();
        self.material.shrink_to_fit();
        self.indices.shrink_to_fit();
        self.triangle_source.shrink_to_fit();
    }

    #[allow(clippy::too_many_arguments)]
    fn push(
        &mut self,
        p: Vec3,
        n: Vec3,
        uv: Vec2,
        color: Vec4,
        fragment: u32,
        kind: SurfaceKind,
        crack: Vec3,
        material: u32,
    ) -> u32 {
        self.positions.push(p);
        self.normals.push(n);
        self.uvs.push(uv);
        self.colors.push(color);
        self.fragment.push(fragment);
        self.kind.push(kind);
        self.crack.push(crack);
        self.material.push(material);
        (self.positions.len() - 1) as u32
    }

    fn triangle(&mut self, idx: [u32; 3], source: u32) {
        self.indices.extend_from_slice(&idx);
        self.triangle_source.push(source);
    }

    /// Number of vertices.
    pub fn vertex_count(&self) -> usize {
        self.positions.len()
    }

    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// One fragment.
#[derive(Clone, Debug, PartialEq)]
pub struct Fragment {
    /// Outer surface only, for the simulation (centre, principal normal, area).
    pub shape: FragmentShape,
    /// Outer surface area (m²); the simulation's mass is area × thickness × density.
    pub area: f32,
    /// Shell thickness (m), as requested.
    pub thickness: f32,
    /// The cell it was cut from: the seed index (or the part index with `use_parts`).
    pub cell: u32,
    /// 0 for the first connected piece of its cell, 1, 2, … for islands split off.
    pub island: u32,
    /// Its vertices in [`RenderMesh`] (contiguous).
    pub vertices: Range<u32>,
    /// Its indices in [`RenderMesh::indices`]: outer, then inner, then side triangles.
    pub indices: Range<u32>,
    /// The outer-surface prefix of `indices`.
    pub outer_indices: Range<u32>,
}

/// What the fracture did.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct FractureReport {
    /// Pieces asked for (cells to cut; the part count with `use_parts`).
    pub requested: u32,
    /// Fragments produced: `cells_nonempty + islands`.
    pub produced: u32,
    /// Seeds placed (equals `requested` unless the surface ran out of distinct points).
    pub seeds: u32,
    /// Cells that received any surface.
    pub cells_nonempty: u32,
    /// Extra fragments from disconnected pieces inside one cell.
    pub islands: u32,
    /// Small islands merged into a neighbouring fragment (not counted in `islands`).
    pub islands_merged: u32,
    /// Input triangles used.
    pub triangles_in: u32,
    /// Input triangles dropped as degenerate (area below [`DEGENERATE_AREA_REL`]).
    pub degenerate_dropped: u32,
    /// Input triangles cut between cells.
    pub triangles_split: u32,
    /// Output slivers dropped (area below [`DEGENERATE_AREA_REL`] × diagonal²).
    pub slivers_dropped: u32,
    /// Their total area (m²): what the fragments lack, negligible by construction.
    pub sliver_area: f64,
    /// Area of the input mesh's usable triangles (m²).
    pub mesh_area: f64,
    /// Total outer area of the fragments (m²): `mesh_area − sliver_area` up to rounding.
    pub fragment_area: f64,
}

/// The fractured model.
#[derive(Clone, Debug, PartialEq)]
pub struct Fractured {
    /// Every fragment's outer, inner and side triangles.
    pub render: RenderMesh,
    /// Ordered by cell, each cell's main piece first; index = `RenderMesh::fragment` value.
    pub fragments: Vec<Fragment>,
    /// The input materials followed by the interior material of inner and side faces.
    pub materials: Vec<Material>,
    /// Index of the interior material in `materials` (= the input's material count).
    pub interior_material: u32,
    /// The cell seeds on the surface (world, m), indexed by `Fragment::cell`; empty with
    /// `use_parts`.
    pub seeds: Vec<Vec3>,
    /// Counts and areas of what was done.
    pub report: FractureReport,
}

/// Cuts `mesh` into fragments; see the module docs for the method.
///
/// # Errors
/// [`FractureError`] for an empty or all-degenerate mesh, non-finite positions, and parameters
/// out of range.
pub fn fracture(mesh: &Mesh, params: &FractureParams) -> Result<Fractured, FractureError> {
    fracture_with_progress(mesh, params, &mut |_| {})
}

/// [`fracture`], telling `progress` the fraction done (0 to 1) after each stage, for a
/// progress bar while a large model is cut.
///
/// # Errors
/// As [`fracture`].
pub fn fracture_with_progress(
    mesh: &Mesh,
    params: &FractureParams,
    progress: &mut dyn FnMut(f32),
) -> Result<Fractured, FractureError> {
    validate(mesh, params)?;
    let bounds = mesh.bounds().ok_or(FractureError::EmptyMesh)?;
    let diag = 2.0 * bounds.radius();
    let rep = weld::weld(&mesh.positions, (diag * WELD_REL).max(f32::MIN_POSITIVE));
    let min_area = DEGENERATE_AREA_REL * f64::from(diag) * f64::from(diag);
    progress(PROGRESS.weld);
    let usable = Usable::select(mesh, &rep, min_area);
    progress(PROGRESS.select);
    if usable.tris.is_empty() {
        return Err(FractureError::NoArea);
    }
    check_pieces(params, usable.tris.len())?;
    let (cut, seeds) = if params.use_parts {
        (cut_by_parts(mesh, &usable), Vec::new())
    } else {
        cut_into_cells(mesh, &rep, &usable, params, bounds, min_area)
    };
    progress(PROGRESS.cut);

    let interior_material = mesh.materials.len() as u32;
    let mesh_area: f64 = usable.areas.iter().sum();
    let asm = assemble::Assembly {
        mesh,
        cut: &cut,
        thickness: params.thickness,
        split_islands: !params.use_parts,
        min_island_area: f64::from(params.min_island) * mesh_area / f64::from(params.pieces.max(1)),
        interior_material,
        rep: &rep,
    }
    .run(&mut |f| progress(PROGRESS.cut + (1.0 - PROGRESS.cut) * f));
    progress(1.0);
    let report = FractureReport {
        requested: if params.use_parts {
            mesh.part_count.max(1)
        } else {
            params.pieces
        },
        produced: asm.fragments.len() as u32,
        seeds: seeds.len() as u32,
        cells_nonempty: asm.cells_nonempty as u32,
        islands: asm.islands as u32,
        islands_merged: asm.islands_merged as u32,
        triangles_in: usable.tris.len() as u32,
        degenerate_dropped: (mesh.triangles.len() - usable.tris.len()) as u32,
        triangles_split: cut.triangles_split as u32,
        slivers_dropped: cut.slivers_dropped as u32,
        sliver_area: cut.sliver_area,
        mesh_area,
        fragment_area: asm.fragments.iter().map(|f| f64::from(f.area)).sum(),
    };
    Ok(Fractured {
        render: asm.render,
        fragments: asm.fragments,
        materials: with_interior_material(&mesh.materials),
        interior_material,
        seeds,
        report,
    })
}

/// The fraction of a cut's time done after each stage (measured natively on a grid of a
/// million triangles: weld 12 %, select 4 %, cut 15 %, assembly the rest).
struct Stages {
    weld: f32,
    select: f32,
    cut: f32,
}

const PROGRESS: Stages = Stages {
    weld: 0.12,
    select: 0.16,
    cut: 0.31,
};

/// Refuses an empty mesh, non-finite positions and parameters out of range (all but
/// `pieces`, whose limit depends on the usable triangles).
fn validate(mesh: &Mesh, params: &FractureParams) -> Result<(), FractureError> {
    if mesh.triangles.is_empty() {
        return Err(FractureError::EmptyMesh);
    }
    if let Some(vertex) = mesh.positions.iter().position(|p| !p.is_finite()) {
        return Err(FractureError::NonFinitePosition { vertex });
    }
    if !(params.thickness.is_finite() && params.thickness >= 0.0) {
        return Err(FractureError::Thickness(params.thickness));
    }
    if !(params.min_island.is_finite() && params.min_island >= 0.0) {
        return Err(FractureError::MinIsland(params.min_island));
    }
    if let Some((p, s)) = params.focus {
        if !(p.is_finite() && s.is_finite() && s >= 0.0) {
            return Err(FractureError::Focus);
        }
    }
    Ok(())
}

/// Refuses a piece count outside 1..=[`MAX_PIECES`] and [`MAX_PIECES_PER_TRIANGLE`] ×
/// `triangles` (unless the parts are used as they are).
fn check_pieces(params: &FractureParams, triangles: usize) -> Result<(), FractureError> {
    let max_pieces = MAX_PIECES.min((triangles as u32).saturating_mul(MAX_PIECES_PER_TRIANGLE));
    if !params.use_parts && !(1..=max_pieces).contains(&params.pieces) {
        return Err(FractureError::Pieces {
            requested: params.pieces,
            max: max_pieces,
        });
    }
    Ok(())
}

/// The input triangles the fracture uses: three distinct welded corners and an area above
/// the degenerate limit (in welded positions).
struct Usable {
    /// Corners as in the mesh (they carry the attributes).
    tris: Vec<[u32; 3]>,
    /// Index of each in the mesh.
    src: Vec<u32>,
    /// Areas (m²).
    areas: Vec<f64>,
    /// Welded corners.
    rep_tris: Vec<[u32; 3]>,
}

impl Usable {
    /// The triangles of `mesh` with welded representatives `rep` whose area exceeds
    /// `min_area`.
    fn select(mesh: &Mesh, rep: &[u32], min_area: f64) -> Self {
        let n = mesh.triangles.len();
        let mut usable = Self {
            tris: Vec::with_capacity(n),
            src: Vec::with_capacity(n),
            areas: Vec::with_capacity(n),
            rep_tris: Vec::with_capacity(n),
        };
        for (i, t) in mesh.triangles.iter().enumerate() {
            let r = t.map(|v| rep[v as usize]);
            let [a, b, c] = r.map(|v| mesh.positions[v as usize].as_dvec3());
            let area = 0.5 * (b - a).cross(c - a).norm();
            if r[0] == r[1] || r[1] == r[2] || r[0] == r[2] || area <= min_area {
                continue;
            }
            usable.tris.push(*t);
            usable.src.push(i as u32);
            usable.areas.push(area);
            usable.rep_tris.push(r);
        }
        usable
    }
}

/// One cell per source part (`Mesh::triangle_part`), nothing cut.
fn cut_by_parts(mesh: &Mesh, usable: &Usable) -> cut::Cut {
    let tris_out = usable
        .tris
        .iter()
        .zip(&usable.src)
        .zip(&usable.rep_tris)
        .map(|((&t, &s), &r)| cut::OutTri {
            geo: r,
            attr: t,
            src: s,
            cell: mesh.triangle_part[s as usize],
        })
        .collect();
    cut::Cut {
        geo_pos: mesh.positions.clone(),
        n_orig: mesh.positions.len() as u32,
        tris: tris_out,
        triangles_split: 0,
        slivers_dropped: 0,
        sliver_area: 0.0,
    }
}

/// Places the seeds and cuts the usable triangles along the cells' borders: the cut and
/// the seeds.
fn cut_into_cells(
    mesh: &Mesh,
    rep: &[u32],
    usable: &Usable,
    params: &FractureParams,
    bounds: Aabb,
    min_area: f64,
) -> (cut::Cut, Vec<Vec3>) {
    let density = params.focus.map(|(focus, strength)| seeds::Density {
        focus,
        strength,
        radius: bounds.radius().max(f32::MIN_POSITIVE),
    });
    let seeds = seeds::place(
        &mesh.positions,
        &usable.rep_tris,
        &usable.areas,
        params.pieces as usize,
        params.seed,
        density,
    );
    let tree = kdtree::KdTree::new(&seeds);
    let cell = nearest_seeds(&mesh.positions, rep, &seeds, &tree);
    let cutter = cut::Cutter {
        positions: &mesh.positions,
        rep,
        seeds: &seeds,
        tree: &tree,
        cell: &cell,
        min_double_area: 2.0 * min_area,
    };
    (cutter.run(&usable.tris, &usable.src), seeds)
}

/// The nearest seed (index, squared distance) of every representative vertex; other
/// vertices get `(u32::MAX, ∞)`. Mesh order is spatially coherent, so the previous answer
/// is a good start.
fn nearest_seeds(
    positions: &[Vec3],
    rep: &[u32],
    seeds: &[Vec3],
    tree: &kdtree::KdTree,
) -> Vec<(u32, f32)> {
    let mut cell = vec![(u32::MAX, f32::INFINITY); positions.len()];
    let mut last = 0u32;
    for (v, &p) in positions.iter().enumerate() {
        if rep[v] as usize == v {
            let start = (last, seeds[last as usize].distance_squared(p));
            cell[v] = tree.nearest_from(p, start);
            last = cell[v].0;
        }
    }
    cell
}

/// The input materials followed by the interior material of inner and side faces.
fn with_interior_material(materials: &[Material]) -> Vec<Material> {
    let mut materials = materials.to_vec();
    materials.push(Material {
        name: "fracture interior".to_owned(),
        base_color: Vec4::new(0.55, 0.52, 0.48, 1.0),
        base_color_texture: None,
        double_sided: false,
    });
    materials
}
