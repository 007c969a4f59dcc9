//! The cut on the wire: the render mesh, the fragments and the report, and their checks.

use std::ops::Range;

use glam::Vec3;

use super::{check, get_materials, in_range, put_materials, Reader, WireError, Writer};
use crate::fracture::{FractureReport, Fractured, Fragment, RenderMesh, SurfaceKind};
use crate::model::Material;
use crate::sim::FragmentShape;

// ---- the cut ------------------------------------------------------------------------------

fn put_range(w: &mut Writer, r: &Range<u32>) {
    w.u32(r.start);
    w.u32(r.end);
}

fn put_report(w: &mut Writer, r: &FractureReport) {
    for v in [
        r.requested,
        r.produced,
        r.seeds,
        r.cells_nonempty,
        r.islands,
        r.islands_merged,
        r.triangles_in,
        r.degenerate_dropped,
        r.triangles_split,
        r.slivers_dropped,
    ] {
        w.u32(v);
    }
    for v in [r.sliver_area, r.mesh_area, r.fragment_area] {
        w.f64(v);
    }
}

fn get_report(r: &mut Reader) -> Result<FractureReport, WireError> {
    let mut u = [0u32; 10];
    for v in &mut u {
        *v = r.u32("report")?;
    }
    Ok(FractureReport {
        requested: u[0],
        produced: u[1],
        seeds: u[2],
        cells_nonempty: u[3],
        islands: u[4],
        islands_merged: u[5],
        triangles_in: u[6],
        degenerate_dropped: u[7],
        triangles_split: u[8],
        slivers_dropped: u[9],
        sliver_area: r.f64("report")?,
        mesh_area: r.f64("report")?,
        fragment_area: r.f64("report")?,
    })
}

/// Writes a cut model, moving its arrays. The fragments' outer surfaces go as two flat
/// arrays with per-fragment counts.
pub fn put_fractured(w: &mut Writer, f: Fractured) {
    put_fractured_head(w, &f);
    let r = f.render;
    w.array(r.positions);
    w.array(r.normals);
    w.array(r.uvs);
    w.array(r.colors);
    w.array(r.fragment);
    w.array(kinds(&r.kind));
    w.array(r.crack);
    w.array(r.material);
    w.array(r.indices);
    w.array(r.triangle_source);
}

/// [`put_fractured`] from a borrow (the same words): the render mesh is copied once, into
/// the sections, instead of cloned and then moved.
pub fn put_fractured_ref(w: &mut Writer, f: &Fractured) {
    put_fractured_head(w, f);
    let r = &f.render;
    w.array_ref(&r.positions);
    w.array_ref(&r.normals);
    w.array_ref(&r.uvs);
    w.array_ref(&r.colors);
    w.array_ref(&r.fragment);
    w.array(kinds(&r.kind));
    w.array_ref(&r.crack);
    w.array_ref(&r.material);
    w.array_ref(&r.indices);
    w.array_ref(&r.triangle_source);
}

fn kinds(k: &[SurfaceKind]) -> Vec<u8> {
    k.iter().map(|&k| k as u8).collect()
}

/// Everything of a cut but its render mesh: materials, report, fragments, their shapes and
/// the seeds.
fn put_fractured_head(w: &mut Writer, f: &Fractured) {
    put_materials(w, &f.materials);
    w.u32(f.interior_material);
    put_report(w, &f.report);
    w.len(f.fragments.len());
    let (mut verts, mut tris) = (Vec::new(), Vec::new());
    for g in &f.fragments {
        w.floats(&[g.area, g.thickness]);
        w.u32(g.cell);
        w.u32(g.island);
        put_range(w, &g.vertices);
        put_range(w, &g.indices);
        put_range(w, &g.outer_indices);
        w.len(g.shape.vertices.len());
        w.len(g.shape.triangles.len());
        verts.extend_from_slice(&g.shape.vertices);
        tris.extend_from_slice(&g.shape.triangles);
    }
    w.array(verts);
    w.array(tris);
    w.array_ref(&f.seeds);
}

/// One fragment's fields before its ranges are checked against the render mesh.
struct FragmentHead {
    area: f32,
    thickness: f32,
    cell: u32,
    island: u32,
    ranges: [(u32, u32); 3],
    shape: (usize, usize),
}

fn get_fragment_head(r: &mut Reader) -> Result<FragmentHead, WireError> {
    let (area, thickness) = (r.f32("fragment")?, r.f32("fragment")?);
    let (cell, island) = (r.u32("fragment")?, r.u32("fragment")?);
    let mut ranges = [(0, 0); 3];
    for x in &mut ranges {
        *x = (r.u32("fragment ranges")?, r.u32("fragment ranges")?);
    }
    Ok(FragmentHead {
        area,
        thickness,
        cell,
        island,
        ranges,
        shape: (r.count("fragment shape")?, r.count("fragment shape")?),
    })
}

fn get_render(r: &mut Reader) -> Result<RenderMesh, WireError> {
    let render = RenderMesh {
        positions: r.array("render positions")?,
        normals: r.array("render normals")?,
        uvs: r.array("render uvs")?,
        colors: r.array("render colours")?,
        fragment: r.array("render fragments")?,
        kind: r
            .array::<u8>("surface kinds")?
            .into_iter()
            .map(|k| match k {
                0 => Ok(SurfaceKind::Outer),
                1 => Ok(SurfaceKind::Inner),
                2 => Ok(SurfaceKind::Side),
                _ => Err(WireError("surface kinds")),
            })
            .collect::<Result<_, _>>()?,
        crack: r.array("cracks")?,
        material: r.array("render materials")?,
        indices: r.array("indices")?,
        triangle_source: r.array("triangle sources")?,
    };
    let n = render.positions.len();
    check(
        [
            render.normals.len(),
            render.uvs.len(),
            render.colors.len(),
            render.fragment.len(),
            render.kind.len(),
            render.crack.len(),
            render.material.len(),
        ] == [n; 7],
        "render vertex arrays",
    )?;
    check(
        render.indices.len().is_multiple_of(3)
            && render.triangle_source.len() == render.indices.len() / 3,
        "render triangles",
    )?;
    check(in_range(&render.indices, n), "indices")?;
    Ok(render)
}

/// Reads what [`put_fractured`] wrote, checked as the fracture's output is.
///
/// # Errors
/// A malformed input.
pub fn get_fractured(r: &mut Reader) -> Result<Fractured, WireError> {
    get_fractured_parts(r)?.assemble()
}

/// What [`put_fractured`] wrote, read and checked array by array but not yet assembled into
/// fragments ([`FracturedParts::assemble`]): the two halves of [`get_fractured`], which the
/// browser runs in two tasks.
pub struct FracturedParts {
    materials: Vec<Material>,
    interior_material: u32,
    report: FractureReport,
    heads: Vec<FragmentHead>,
    verts: Vec<Vec3>,
    tris: Vec<[u32; 3]>,
    seeds: Vec<Vec3>,
    render: RenderMesh,
}

/// The first half of [`get_fractured`].
///
/// # Errors
/// A malformed input.
pub fn get_fractured_parts(r: &mut Reader) -> Result<FracturedParts, WireError> {
    let materials = get_materials(r)?;
    let interior_material = r.u32("interior material")?;
    let report = get_report(r)?;
    let heads = (0..r.count("fragments")?)
        .map(|_| get_fragment_head(r))
        .collect::<Result<Vec<_>, _>>()?;
    let verts = r.array("fragment vertices")?;
    let tris = r.array("fragment triangles")?;
    let seeds = r.array("seeds")?;
    let render = get_render(r)?;
    check(in_range(&render.fragment, heads.len()), "render fragments")?;
    check(
        in_range(&render.material, materials.len()),
        "render materials",
    )?;
    Ok(FracturedParts {
        materials,
        interior_material,
        report,
        heads,
        verts,
        tris,
        seeds,
        render,
    })
}

impl FracturedParts {
    /// The second half of [`get_fractured`]: the fragments, each checked against the arrays.
    ///
    /// # Errors
    /// A malformed input.
    pub fn assemble(self) -> Result<Fractured, WireError> {
        let Self {
            materials,
            interior_material,
            report,
            heads,
            verts,
            tris,
            seeds,
            render,
        } = self;
        let (mut v0, mut t0) = (0usize, 0usize);
        let mut fragments = Vec::with_capacity(heads.len());
        for h in heads {
            let (nv, nt) = h.shape;
            let vertices = verts.get(v0..v0 + nv).ok_or(WireError("fragment shapes"))?;
            let triangles = tris.get(t0..t0 + nt).ok_or(WireError("fragment shapes"))?;
            check(
                in_range(bytemuck::cast_slice(triangles), nv),
                "fragment shapes",
            )?;
            (v0, t0) = (v0 + nv, t0 + nt);
            let [v, i, o] = h.ranges;
            let range = |(a, b): (u32, u32), len: usize, what| {
                check(a <= b && b as usize <= len, what).map(|()| a..b)
            };
            fragments.push(Fragment {
                shape: FragmentShape {
                    vertices: vertices.to_vec(),
                    triangles: triangles.to_vec(),
                },
                area: h.area,
                thickness: h.thickness,
                cell: h.cell,
                island: h.island,
                vertices: range(v, render.positions.len(), "fragment vertices")?,
                indices: range(i, render.indices.len(), "fragment indices")?,
                outer_indices: range(o, render.indices.len(), "fragment indices")?,
            });
        }
        check(v0 == verts.len() && t0 == tris.len(), "fragment shapes")?;
        Ok(Fractured {
            render,
            fragments,
            materials,
            interior_material,
            seeds,
            report,
        })
    }
}
