//! Fracture: area conservation, coverage, counts, straight cracks, shells, determinism, on
//! open, closed, concave, non-manifold, disjoint and multi-material meshes.

#[path = "common/meshes.rs"]
mod meshes;

use blastfield::fracture::{
    fracture, whole, FractureError, FractureParams, Fractured, SurfaceKind, DEGENERATE_AREA_REL,
    NO_CRACK,
};
use blastfield::model::{Material, Mesh};
use glam::{DVec3, Vec3, Vec4};

fn params(pieces: u32, thickness: f32) -> FractureParams {
    FractureParams {
        pieces,
        thickness,
        ..FractureParams::default()
    }
}

fn tri_area(p: [Vec3; 3]) -> f64 {
    let [a, b, c] = p.map(|q| q.as_dvec3());
    0.5 * (b - a).cross(c - a).length()
}

/// FNV-1a over the bits of everything the renderer and the simulation read.
fn fingerprint(f: &Fractured) -> u64 {
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let mut eat = |x: u32| {
        for b in x.to_le_bytes() {
            h = (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3);
        }
    };
    let r = &f.render;
    for v in 0..r.vertex_count() {
        for x in r.positions[v]
            .to_array()
            .into_iter()
            .chain(r.normals[v].to_array())
        {
            eat(x.to_bits());
        }
        for x in r.crack[v].to_array().into_iter().chain(r.uvs[v].to_array()) {
            eat(x.to_bits());
        }
        eat(r.fragment[v]);
        eat(r.kind[v] as u32);
        eat(r.material[v]);
    }
    r.indices.iter().for_each(|&i| eat(i));
    for fr in &f.fragments {
        fr.shape
            .vertices
            .iter()
            .for_each(|p| p.to_array().iter().for_each(|x| eat(x.to_bits())));
        eat(fr.area.to_bits());
    }
    h
}

/// Every invariant that holds for any mesh and parameters; returns the result for more.
fn check(mesh: &Mesh, p: &FractureParams) -> Fractured {
    check_folds(mesh, p, 0.0)
}

/// [`check`], allowing this fraction of inner triangles to fold over (where the shell is
/// thicker than the surface's radius of curvature).
fn check_folds(mesh: &Mesh, p: &FractureParams, folds: f64) -> Fractured {
    let f = fracture(mesh, p).expect("fracture");
    check_counts(&f, p);
    check_area_and_winding(mesh, &f, folds);
    check_vertices(&f);
    check_fragments(&f, p);
    check_shells(&f, p);
    if !p.use_parts {
        check_straight_cracks(mesh, &f);
    }
    f
}

/// Fragments, cells, seeds and islands add up.
fn check_counts(f: &Fractured, p: &FractureParams) {
    let rep = &f.report;
    assert_eq!(rep.produced as usize, f.fragments.len());
    assert_eq!(rep.produced, rep.cells_nonempty + rep.islands, "{rep:?}");
    if !p.use_parts {
        assert_eq!(rep.seeds, p.pieces, "all seeds placed");
        assert_eq!(
            rep.cells_nonempty, p.pieces,
            "every seed owns surface: {rep:?}"
        );
        let islands = f.fragments.iter().filter(|fr| fr.island > 0).count();
        assert_eq!(islands as u32, rep.islands);
    }
}

/// Area is conserved in total and per input triangle; triangles are finite, of one kind, wound
/// as their normals (inner ones may fold over by the fraction `folds`).
fn check_area_and_winding(mesh: &Mesh, f: &Fractured, folds: f64) {
    let r = &f.render;
    let diag = f64::from(2.0 * mesh.bounds().unwrap().radius());
    let min_area = DEGENERATE_AREA_REL * diag * diag;
    let total: f64 = f.fragments.iter().map(|fr| f64::from(fr.area)).sum();
    let mesh_area = mesh.area();
    assert!(
        (total - mesh_area).abs() <= 1e-4 * mesh_area,
        "area {total} vs {mesh_area}"
    );
    let mut per_src = vec![0.0f64; mesh.triangles.len()];
    let (mut wrong_winding, mut inner, mut inner_folded) = (0, 0, 0);
    for (t, idx) in r.indices.chunks(3).enumerate() {
        let q = [0, 1, 2].map(|k| r.positions[idx[k] as usize]);
        let a = tri_area(q);
        assert!(
            a.is_finite() && q.iter().all(|v| v.is_finite()),
            "NaN triangle {t}"
        );
        let kinds = [0, 1, 2].map(|k| r.kind[idx[k] as usize]);
        assert!(
            kinds.iter().all(|&k| k == kinds[0]),
            "mixed kinds in one triangle"
        );
        // Winding agrees with the shading normals (the renderer may cull back faces).
        let n = (q[1] - q[0]).cross(q[2] - q[0]);
        let shade: Vec3 = idx.iter().map(|&i| r.normals[i as usize]).sum();
        if kinds[0] == SurfaceKind::Inner {
            inner += 1;
            inner_folded += usize::from(n.dot(shade) <= 0.0);
        } else if kinds[0] == SurfaceKind::Side {
            assert!(
                n.dot(shade) > 0.0,
                "side triangle {t} winds against its normals"
            );
        } else {
            wrong_winding += usize::from(n.dot(shade) <= 0.0);
        }
        if kinds[0] == SurfaceKind::Outer {
            assert!(a > min_area, "degenerate outer triangle {t}: {a}");
            per_src[r.triangle_source[t] as usize] += a;
        }
    }
    // Outer triangles keep the input's winding, so they agree wherever the input does.
    let input_wrong = mesh
        .triangles
        .iter()
        .filter(|t| {
            let [a, b, c] = t.map(|i| mesh.positions[i as usize]);
            let shade: Vec3 = t.iter().map(|&i| mesh.normals[i as usize]).sum();
            (b - a).cross(c - a).dot(shade) <= 0.0
        })
        .count();
    if input_wrong == 0 {
        assert_eq!(
            wrong_winding, 0,
            "outer triangles wind against their normals"
        );
    }
    assert!(
        inner_folded as f64 <= folds * inner as f64,
        "{inner_folded} of {inner} inner triangles fold over"
    );
    for (i, tri) in mesh.triangles.iter().enumerate() {
        let want = f64::from(mesh.triangle_area(tri));
        let got = per_src[i];
        assert!(
            (got - want).abs() <= 1e-4 * want + 4.0 * min_area,
            "triangle {i} covered {got} of {want}"
        );
    }
}

/// Vertices: finite, unit normals, valid ids, crack data sane.
fn check_vertices(f: &Fractured) {
    let r = &f.render;
    assert_eq!(r.triangle_source.len(), r.triangle_count());
    for v in 0..r.vertex_count() {
        assert!(r.positions[v].is_finite() && r.uvs[v].is_finite() && r.colors[v].is_finite());
        assert!(
            (r.normals[v].length() - 1.0).abs() < 1e-3,
            "normal {v}: {}",
            r.normals[v]
        );
        let c = r.crack[v];
        assert!(c.is_finite() && c.min_element() >= 0.0 && c.max_element() <= NO_CRACK);
        assert!((r.material[v] as usize) < f.materials.len());
        let interior = r.kind[v] != SurfaceKind::Outer;
        assert_eq!(
            interior,
            r.material[v] == f.interior_material,
            "interior material"
        );
    }
}

/// Fragments: ranges, shapes, areas.
fn check_fragments(f: &Fractured, p: &FractureParams) {
    let r = &f.render;
    for (i, fr) in f.fragments.iter().enumerate() {
        assert!(fr.area > 0.0 && !fr.shape.triangles.is_empty());
        assert_eq!(fr.thickness, p.thickness);
        let props = fr.shape.props();
        assert!((props.area - fr.area).abs() <= 1e-4 * fr.area, "shape area");
        assert!(props.centre.is_finite() && props.normal.is_finite());
        let outer = (fr.outer_indices.end - fr.outer_indices.start) as usize / 3;
        assert_eq!(outer, fr.shape.triangles.len());
        for &ix in &r.indices[fr.indices.start as usize..fr.indices.end as usize] {
            assert!(fr.vertices.contains(&ix));
            assert_eq!(r.fragment[ix as usize] as usize, i);
        }
    }
    let last = f.fragments.last().unwrap();
    assert_eq!(last.indices.end as usize, r.indices.len());
    assert_eq!(last.vertices.end as usize, r.vertex_count());
}

/// Inner and side faces exactly when the shell has a thickness.
fn check_shells(f: &Fractured, p: &FractureParams) {
    let r = &f.render;
    let has = |k: SurfaceKind| r.kind.contains(&k);
    if p.thickness > 0.0 {
        assert!(has(SurfaceKind::Inner), "inner faces missing");
    } else {
        assert!(
            !has(SurfaceKind::Inner) && !has(SurfaceKind::Side),
            "shell without thickness"
        );
    }
}

/// Every crack point (an outer vertex that is no input vertex) lies on the bisector plane of
/// its two nearest seeds.
fn check_straight_cracks(mesh: &Mesh, f: &Fractured) {
    let input: std::collections::HashSet<[u32; 3]> = mesh
        .positions
        .iter()
        .map(|p| p.to_array().map(f32::to_bits))
        .collect();
    let seeds: Vec<DVec3> = f.seeds.iter().map(|s| s.as_dvec3()).collect();
    let r = &f.render;
    // Brute-force nearest seeds: test a sample of at most ~3000 crack points.
    let stride = (r.vertex_count() * f.seeds.len() / 200_000_000).max(1);
    let mut checked = 0;
    for v in (0..r.vertex_count()).step_by(stride) {
        if r.kind[v] != SurfaceKind::Outer
            || input.contains(&r.positions[v].to_array().map(f32::to_bits))
        {
            continue;
        }
        let x = r.positions[v].as_dvec3();
        let (mut b0, mut b1) = ((f64::INFINITY, 0), (f64::INFINITY, 0));
        for (i, s) in seeds.iter().enumerate() {
            let d = s.distance_squared(x);
            if d < b0.0 {
                b1 = b0;
                b0 = (d, i);
            } else if d < b1.0 {
                b1 = (d, i);
            }
        }
        let (s0, s1) = (seeds[b0.1], seeds[b1.1]);
        let sep = s0.distance(s1);
        let off = (x - 0.5 * (s0 + s1)).dot(s1 - s0) / sep;
        assert!(
            off.abs() <= 1e-5 * sep,
            "crack point {x} is {off} off the bisector (seed gap {sep})"
        );
        checked += 1;
    }
    if f.report.triangles_split > 0 {
        assert!(checked > 0, "no crack points found");
    }
}

#[test]
fn sphere_basic() {
    let m = meshes::uv_sphere(40, 60, 1.0);
    let f = check(&m, &params(86, 0.02));
    assert_eq!(
        f.fragments.len(),
        86,
        "a sphere has no islands: {:?}",
        f.report
    );
    assert!(f.report.triangles_split > 0);
    // Closed surface: side walls only along cracks, and cracks exist.
    assert!(f.render.kind.contains(&SurfaceKind::Side));
    assert!(f.render.crack.iter().any(|c| c.min_element() < NO_CRACK));
    // Even seeds: on a sphere the cells are similar. Measured max/min ≈ 2.
    let (lo, hi) = f
        .fragments
        .iter()
        .fold((f32::INFINITY, 0.0f32), |(lo, hi), fr| {
            (lo.min(fr.area), hi.max(fr.area))
        });
    assert!(hi / lo < 3.0, "area ratio {}", hi / lo);
}

#[test]
fn thickness_zero_has_no_shell() {
    let m = meshes::uv_sphere(20, 30, 1.0);
    let f = check(&m, &params(30, 0.0));
    assert!(f.render.kind.iter().all(|&k| k == SurfaceKind::Outer));
}

#[test]
fn one_piece_has_no_cracks() {
    let m = meshes::uv_sphere(20, 30, 1.0);
    let f = check(&m, &params(1, 0.01));
    assert_eq!(f.fragments.len(), 1);
    assert_eq!(f.report.triangles_split, 0);
    assert!(f.render.crack.iter().all(|c| c.min_element() == NO_CRACK));
    // Closed and in one piece: no boundary, so no side walls.
    assert!(!f.render.kind.contains(&SurfaceKind::Side));
}

#[test]
fn open_cylinder_walls_on_open_border() {
    let m = meshes::open_cylinder(20, 48);
    let f = check(&m, &params(1, 0.01));
    assert!(
        f.render.kind.contains(&SurfaceKind::Side),
        "open border gets walls"
    );
    check(&m, &params(50, 0.01));
}

#[test]
fn concave_coarse_l_box() {
    // 20 triangles, 200 cells: most cells lie inside single triangles.
    let m = meshes::l_box();
    let f = check(&m, &params(200, 0.01));
    assert!(f.report.triangles_split as usize == m.triangles.len());
    check(&meshes::subdivide(&m, 3), &params(60, 0.01));
}

#[test]
fn non_manifold_book() {
    let m = meshes::book(12);
    let f = check(&m, &params(40, 0.005));
    assert!(f.render.kind.contains(&SurfaceKind::Side));
    check(&m, &params(1, 0.005));
}

#[test]
fn disjoint_cubes_split_into_islands() {
    let m = meshes::merge(&[
        meshes::cuboid(Vec3::ZERO, Vec3::ONE),
        meshes::cuboid(Vec3::new(3.0, 0.0, 0.0), Vec3::new(4.0, 1.0, 1.0)),
    ]);
    let f = check(&m, &params(1, 0.01));
    assert_eq!(f.fragments.len(), 2);
    assert_eq!(f.report.islands, 1);
    assert_eq!(f.fragments[1].island, 1);
    check(&m, &params(30, 0.01));
    check(&meshes::subdivide(&m, 2), &params(30, 0.01));
}

#[test]
fn close_sheets_islands_reported() {
    // Cells reach across the 1 cm gap: each becomes two fragments.
    let m = meshes::close_sheets(16);
    let f = check(&m, &params(20, 0.0));
    assert!(f.report.islands >= 10, "{:?}", f.report);
}

#[test]
fn whole_is_the_mesh_in_one_fragment_with_a_vertex_per_material() {
    let mut m = meshes::subdivide(&meshes::cuboid(Vec3::ZERO, Vec3::ONE), 2);
    m.materials.push(Material {
        name: "second".into(),
        ..Material::default()
    });
    m.triangle_material
        .iter_mut()
        .skip(1)
        .step_by(2)
        .for_each(|t| *t = 1);
    let f = whole(&m).expect("whole");
    check_area_and_winding(&m, &f, 0.0);
    check_vertices(&f);
    check_fragments(&f, &params(1, 0.0));
    assert_eq!(f.fragments.len(), 1);
    let r = &f.render;
    assert!(r.kind.iter().all(|&k| k == SurfaceKind::Outer));
    assert!(r.crack.iter().all(|c| c.min_element() == NO_CRACK));
    assert_eq!(
        r.triangle_source,
        (0..m.triangles.len() as u32).collect::<Vec<_>>()
    );
    // Each corner is the mesh's vertex, with its triangle's material; vertices where the two
    // materials meet are split, the others shared.
    for (t, tri) in m.triangles.iter().enumerate() {
        for (k, &v) in tri.iter().enumerate() {
            let at = r.indices[3 * t + k] as usize;
            assert_eq!(r.positions[at], m.positions[v as usize]);
            assert_eq!(r.material[at], m.triangle_material[t]);
        }
    }
    assert!(r.vertex_count() > m.positions.len() && r.vertex_count() < 2 * m.positions.len());
    assert_eq!(f.interior_material, 2);

    let mut bad = m.clone();
    bad.positions[3].x = f32::NAN;
    assert!(matches!(
        whole(&bad),
        Err(FractureError::NonFinitePosition { vertex: 3 })
    ));
    assert!(matches!(
        whole(&Mesh::default()),
        Err(FractureError::EmptyMesh)
    ));
}

#[test]
fn multi_material_and_parts() {
    let mut a = meshes::subdivide(&meshes::cuboid(Vec3::ZERO, Vec3::ONE), 2);
    a.colors
        .iter_mut()
        .for_each(|c| *c = Vec4::new(1.0, 0.0, 0.0, 1.0));
    let mut b = meshes::uv_sphere(16, 24, 0.5);
    b.positions
        .iter_mut()
        .for_each(|p| *p += Vec3::new(0.5, 1.7, 0.5));
    b.materials = vec![Material {
        name: "blue".into(),
        base_color: Vec4::new(0.0, 0.0, 1.0, 1.0),
        ..Material::default()
    }];
    let m = meshes::merge(&[a, b]);
    assert_eq!(m.materials.len(), 2);
    let f = check(&m, &params(40, 0.01));
    assert_eq!(f.interior_material, 2);
    assert_eq!(f.materials[2].name, "fracture interior");
    let outer_mats: std::collections::BTreeSet<u32> = (0..f.render.vertex_count())
        .filter(|&v| f.render.kind[v] == SurfaceKind::Outer)
        .map(|v| f.render.material[v])
        .collect();
    assert_eq!(outer_mats.into_iter().collect::<Vec<_>>(), vec![0, 1]);
    // Colours interpolate, never invent: red cube stays red.
    for v in 0..f.render.vertex_count() {
        if f.render.material[v] == 0 {
            assert_eq!(f.render.colors[v], Vec4::new(1.0, 0.0, 0.0, 1.0));
        }
    }
    // One fragment per part.
    let pre = FractureParams {
        use_parts: true,
        ..params(0, 0.01)
    };
    let f = check(&m, &pre);
    assert_eq!(f.fragments.len(), 2);
    assert_eq!(f.report.triangles_split, 0);
    assert!(
        f.render.crack.iter().all(|c| c.min_element() == NO_CRACK),
        "parts do not touch"
    );
}

#[test]
fn deterministic_per_seed() {
    let m = meshes::open_cylinder(30, 40);
    let p = params(70, 0.01);
    let a = fracture(&m, &p).unwrap();
    let b = fracture(&m, &p).unwrap();
    assert_eq!(fingerprint(&a), fingerprint(&b));
    assert_eq!(a, b);
    let c = fracture(&m, &FractureParams { seed: 2, ..p }).unwrap();
    assert_ne!(fingerprint(&a), fingerprint(&c));
}

#[test]
fn focus_makes_small_fragments_near_the_blast() {
    let m = meshes::uv_sphere(60, 90, 1.0);
    let blast = Vec3::new(0.0, 0.0, 1.2);
    let p = FractureParams {
        focus: Some((blast, 8.0)),
        ..params(200, 0.01)
    };
    let f = check(&m, &p);
    let (mut near, mut far) = (Vec::new(), Vec::new());
    for fr in &f.fragments {
        let c = fr.shape.props().centre;
        if c.distance(blast) < 0.7 {
            near.push(fr.area);
        } else if c.distance(blast) > 1.8 {
            far.push(fr.area);
        }
    }
    let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
    assert!(!near.is_empty() && !far.is_empty());
    assert!(
        mean(&far) > 3.0 * mean(&near),
        "near {} far {}",
        mean(&near),
        mean(&far)
    );
}

#[test]
fn many_pieces_on_a_fine_sphere() {
    let m = meshes::sphere_with_triangles(40_000);
    let f = check(&m, &params(5_000, 0.005));
    assert_eq!(f.fragments.len(), 5_000);
}

#[test]
fn errors() {
    let m = meshes::uv_sphere(8, 8, 1.0);
    let err = |mesh: &Mesh, p: FractureParams| fracture(mesh, &p).unwrap_err();
    assert_eq!(
        err(&Mesh::default(), params(4, 0.0)),
        FractureError::EmptyMesh
    );
    assert!(matches!(
        err(&m, params(0, 0.0)),
        FractureError::Pieces { requested: 0, .. }
    ));
    assert!(matches!(
        err(&m, params(200_000, 0.0)),
        FractureError::Pieces { .. }
    ));
    let max = m.triangles.len() as u32 * blastfield::fracture::MAX_PIECES_PER_TRIANGLE;
    assert_eq!(
        err(&m, params(max + 1, 0.0)),
        FractureError::Pieces {
            requested: max + 1,
            max
        }
    );
    assert!(fracture(&m, &params(max, 0.0)).is_ok());
    assert!(matches!(
        err(&m, params(4, f32::NAN)),
        FractureError::Thickness(_)
    ));
    assert!(matches!(
        err(&m, params(4, -1.0)),
        FractureError::Thickness(_)
    ));
    let p = FractureParams {
        focus: Some((Vec3::NAN, 1.0)),
        ..params(4, 0.0)
    };
    assert_eq!(err(&m, p), FractureError::Focus);
    let mut bad = m.clone();
    bad.positions[3].x = f32::INFINITY;
    assert_eq!(
        err(&bad, params(4, 0.0)),
        FractureError::NonFinitePosition { vertex: 3 }
    );
    let mut flat = m.clone();
    flat.positions.iter_mut().for_each(|p| *p = Vec3::ONE);
    assert_eq!(err(&flat, params(4, 0.0)), FractureError::NoArea);
    // Messages a user can act on.
    assert!(err(&m, params(0, 0.0)).to_string().contains("choose 1 to"));
}

#[test]
fn degenerate_input_triangles_are_dropped_and_counted() {
    let mut m = meshes::uv_sphere(10, 12, 1.0);
    m.triangles.push([0, 0, 1]);
    m.triangle_material.push(0);
    m.triangle_part.push(0);
    let f = fracture(&m, &params(10, 0.0)).unwrap();
    assert_eq!(f.report.degenerate_dropped, 1);
}

/// The built-in teapot: open, non-manifold where spout and handle pierce the body, concave.
mod teapot {
    use super::*;
    use blastfield::model::teapot::teapot_default;

    /// The default 5 mm shell is thicker than the spout lip's radius of curvature: measured
    /// 0.4 % of the inner triangles fold over there (none at 1 mm); allowed 1 %.
    const FOLDS: f64 = 0.01;

    #[test]
    fn teapot_86_area_ratio_bounded() {
        let m = teapot_default();
        // Measured max/min fragment area over seeds 0..10: 4.9 to 7.3 (the smallest fragments
        // are islands just above the merge threshold of 0.25 × the mean cell area).
        for seed in 0..4 {
            let p = FractureParams {
                seed,
                ..FractureParams::default()
            };
            let f = check_folds(&m, &p, FOLDS);
            let areas = f.fragments.iter().map(|fr| fr.area);
            let (lo, hi) = (
                areas.clone().fold(f32::INFINITY, f32::min),
                areas.fold(0.0, f32::max),
            );
            assert!(hi / lo < 10.0, "seed {seed}: area ratio {}", hi / lo);
            assert!(
                f.report.islands > 0,
                "the teapot's separate sheets give islands"
            );
            assert!(f.report.islands_merged > 0);
            assert!(f.render.kind.contains(&SurfaceKind::Side));
            if seed == 0 {
                let again = fracture(&m, &p).unwrap();
                assert_eq!(fingerprint(&f), fingerprint(&again), "same bits");
            }
        }
    }

    #[test]
    fn teapot_open_border_and_no_merge() {
        let m = teapot_default();
        let one = FractureParams {
            pieces: 1,
            thickness: 0.001,
            ..FractureParams::default()
        };
        let f = check(&m, &one);
        // Lid, body, handle and spout are separate sheets.
        assert!(f.fragments.len() >= 4, "{:?}", f.report);
        assert!(
            f.render.kind.contains(&SurfaceKind::Side),
            "open rim gets walls"
        );
        let p = FractureParams {
            min_island: 0.0,
            ..FractureParams::default()
        };
        let f = check_folds(&m, &p, FOLDS);
        assert_eq!(f.report.islands_merged, 0);
    }

    #[test]
    fn teapot_20000_pieces() {
        let m = teapot_default();
        let p = FractureParams {
            pieces: 20_000,
            ..FractureParams::default()
        };
        let f = check_folds(&m, &p, FOLDS);
        assert!(f.fragments.len() >= 20_000);
    }
}

/// The render mesh holds what it uses: in wasm every reserved byte is memory the page keeps
/// (the upper-bound reservation once held 2.7× the teapot's vertices).
#[test]
fn the_cut_keeps_no_reserved_slack() {
    let mesh = blastfield::model::teapot_default();
    let f = fracture(&mesh, &FractureParams::default()).unwrap();
    let r = &f.render;
    let slack = |cap: usize, len: usize| cap <= len + len / 32 + 16;
    assert!(
        slack(r.positions.capacity(), r.positions.len()),
        "{} of {}",
        r.positions.capacity(),
        r.positions.len()
    );
    assert!(slack(r.colors.capacity(), r.colors.len()));
    assert!(slack(r.crack.capacity(), r.crack.len()));
    assert!(slack(r.indices.capacity(), r.indices.len()));
}
