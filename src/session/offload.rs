//! Loading and cutting somewhere else: the browser runs them in a worker (a second instance
//! of the library) so that the page keeps drawing while a large model is parsed and cut.
//!
//! The page asks its session for a [`CutRequest`] (what to cut and how), packs it with the
//! [`Source`] for the worker, which runs [`run_cut`] and packs the [`CutResult`] back; the
//! page's session then puts it in place with [`Session::install_cut`], exactly as the same
//! action done in place would have left it.
//!
//! A bake goes the same way: [`Session::request_bake`] packs the scene as the session shows it
//! (its fragments, settings and blast point) into a [`BakeRequest`], from which [`run_bake`]
//! writes the same file as [`Session::bake`], so the page's own build needs no baker.

use super::wire::{self, Packed, Reader, WireError, Writer};
use super::{Clock, Model, ModelInfo, Session, SessionError};
use crate::bake::{self, BakeOptions, BakeStats};
use crate::camera::OrbitCamera;
use crate::fracture::Fractured;
use crate::fracture::{FractureError, FractureParams, MAX_PIECES};
use crate::model::{Aabb, Resources};
use crate::scene::{CutModel, Scene, Settings};
use crate::sim::{BlastSpec, Units};
use glam::Vec3;

/// The farthest start view a packed cut may hold (m): a camera a thousand million kilometres
/// away is damage, not a view of a model.
const MAX_CAMERA_DISTANCE: f32 = 1e12;

/// A cut made elsewhere, simulated and ready to be put in place ([`Session::build_cut`]).
pub struct BuiltCut {
    model: Option<Model>,
    scene: Scene,
    settings: Settings,
    cut_ms: f64,
    reframe: bool,
}

/// What a cut made elsewhere needs besides the model: the cut and the settings.
#[derive(Clone, Debug, PartialEq)]
pub struct CutRequest {
    /// Pieces, seed, parts (the thickness comes from the settings).
    pub cut: FractureParams,
    /// Parameters, mode and units.
    pub settings: Settings,
}

/// The model a cut starts from.
pub enum Source<'a> {
    /// A `.glb`/`.gltf` called `name`; `resources` holds the external files it refers to.
    Gltf {
        /// The file's name.
        name: &'a str,
        /// Its bytes.
        bytes: &'a [u8],
        /// Its external files.
        resources: &'a dyn Resources,
    },
    /// The built-in teapot.
    Teapot,
    /// The model a session already shows (a re-cut).
    Model(Box<Model>),
}

/// A finished cut: the model when it is a new one, its fragments, and what the cut took.
#[derive(Clone, Debug, PartialEq)]
pub struct CutResult {
    /// The newly loaded model (`None` for a re-cut of the session's own).
    pub model: Option<Model>,
    /// The fragments.
    pub cut_model: CutModel,
    /// Milliseconds the load and cut took.
    pub cut_ms: f64,
}

/// The share of a load's progress that parsing takes (12 % of a million-triangle grid's load
/// and cut natively).
const PARSE_SHARE: f32 = 0.12;

/// Loads (for a file or the teapot) and cuts `source` as `request` says; `progress` hears
/// the fraction done (0 to 1) now and then.
///
/// # Errors
/// A file the loader rejects, or a model that cannot be cut with these settings.
pub fn run_cut(
    request: &CutRequest,
    source: Source<'_>,
    clock: Clock,
    progress: &mut dyn FnMut(f32),
) -> Result<CutResult, SessionError> {
    let t0 = clock();
    let (model, fresh, from) = match source {
        Source::Gltf {
            name,
            bytes,
            resources,
        } => {
            progress(0.0);
            let m = Model::from_gltf(name, bytes, resources)?;
            progress(PARSE_SHARE);
            (m, true, PARSE_SHARE)
        }
        Source::Teapot => (Model::teapot(), true, 0.0),
        Source::Model(m) => (*m, false, 0.0),
    };
    let mut scaled = |f: f32| progress(from + (1.0 - from) * f);
    let cut_model = CutModel::new(&model.mesh, &request.cut, &request.settings, &mut scaled)
        .map_err(|error| SessionError::Scene {
            name: model.name.clone(),
            error,
        })?;
    Ok(CutResult {
        model: fresh.then_some(model),
        cut_model,
        cut_ms: clock() - t0,
    })
}

impl CutRequest {
    /// Packs the request.
    pub fn pack(&self) -> Packed {
        let mut w = Writer::default();
        self.put(&mut w);
        w.finish()
    }

    fn put(&self, w: &mut Writer) {
        wire::put_cut(w, &self.cut);
        wire::put_settings(w, &self.settings);
    }

    fn get(r: &mut Reader) -> Result<Self, WireError> {
        Ok(Self {
            cut: wire::get_cut(r)?,
            settings: wire::get_settings(r)?,
        })
    }

    /// The request and, after it, the model to re-cut (for a worker that holds no model).
    pub fn pack_with_model(&self, model: &Model) -> Packed {
        let mut w = Writer::default();
        self.put(&mut w);
        put_model(&mut w, model.clone());
        w.finish()
    }

    /// Reads what [`CutRequest::pack`] or [`CutRequest::pack_with_model`] wrote.
    ///
    /// # Errors
    /// A malformed input.
    pub fn unpack(packed: Packed) -> Result<(Self, Option<Model>), WireError> {
        let mut r = Reader::new(packed);
        let request = Self::get(&mut r)?;
        if r.is_done() {
            return Ok((request, None));
        }
        let model = get_model(&mut r)?;
        if !r.is_done() {
            return Err(WireError("trailing data"));
        }
        Ok((request, Some(model)))
    }
}

/// Packs a model alone, as [`CutRequest::pack_with_model`] appends it: a request packed with
/// [`CutRequest::pack`] followed by this reads as that request with this model.
pub fn pack_model(model: &Model) -> Packed {
    let mut w = Writer::default();
    put_model(&mut w, model.clone());
    w.finish()
}

fn put_model(w: &mut Writer, m: Model) {
    w.str(&m.name);
    w.len(m.warnings.len());
    m.warnings.iter().for_each(|s| w.str(s));
    wire::put_mesh(w, m.mesh);
}

fn get_model(r: &mut Reader) -> Result<Model, WireError> {
    let name = r.str("model name")?;
    let warnings = (0..r.count("warnings")?)
        .map(|_| r.str("warning"))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Model::new(wire::get_mesh(r)?, name, warnings))
}

impl CutResult {
    /// Packs the result, moving its arrays.
    pub fn pack(self) -> Packed {
        let mut w = Writer::default();
        w.f64(self.cut_ms);
        let c = &self.cut_model;
        put_cut_view(&mut w, &c.bounds, &c.start_view, c.blast_point);
        wire::put_fractured(&mut w, self.cut_model.fractured);
        w.bool(self.model.is_some());
        if let Some(m) = self.model {
            put_model(&mut w, m);
        }
        w.finish()
    }

    /// Reads what [`CutResult::pack`] wrote.
    ///
    /// # Errors
    /// A malformed input.
    pub fn unpack(packed: Packed) -> Result<Self, WireError> {
        let mut reading = Self::unpack_first(packed)?;
        while !reading.read_next()? {}
        reading.finish()
    }

    /// The first part of [`CutResult::unpack`]: the scalars and the fragments' arrays, read
    /// and checked; [`CutReading::read_next`] reads the rest a part at a time (the browser reads
    /// each in a task of its own).
    ///
    /// # Errors
    /// A malformed input.
    pub fn unpack_first(packed: Packed) -> Result<CutReading, WireError> {
        Self::read_first(Reader::new(packed))
    }

    /// [`CutResult::unpack_first`] from where `r` stands.
    fn read_first(mut r: Reader) -> Result<CutReading, WireError> {
        let cut_ms = r.f64("time")?;
        if !(cut_ms.is_finite() && cut_ms >= 0.0) {
            return Err(WireError("time"));
        }
        let mut corner = || -> Result<glam::Vec3, WireError> {
            Ok(glam::Vec3::new(
                r.f32("bounds")?,
                r.f32("bounds")?,
                r.f32("bounds")?,
            ))
        };
        let bounds = Aabb {
            min: corner()?,
            max: corner()?,
        };
        let target = corner()?;
        let mut angle = || r.f32("camera");
        let start_view = OrbitCamera {
            target,
            yaw: angle()?,
            pitch: angle()?,
            distance: angle()?,
            fov_y: angle()?,
        };
        let finite = [
            start_view.yaw,
            start_view.pitch,
            start_view.distance,
            start_view.fov_y,
        ];
        // Finite is not enough: a distance near f32::MAX overflows once the view is widened
        // for a narrow canvas, and a field of view outside (0, π) has no projection.
        let sane = start_view.distance > 0.0
            && start_view.distance < MAX_CAMERA_DISTANCE
            && start_view.fov_y > 0.0
            && start_view.fov_y < std::f32::consts::PI;
        if !(target.is_finite() && finite.iter().all(|x| x.is_finite()) && sane) {
            return Err(WireError("camera"));
        }
        let blast_point = Vec3::new(r.f32("blast")?, r.f32("blast")?, r.f32("blast")?);
        let inside = blast_point.cmpge(bounds.min).all() && blast_point.cmple(bounds.max).all();
        if !(blast_point.is_finite() && inside) {
            return Err(WireError("blast point"));
        }
        let parts = wire::get_fractured_parts(&mut r)?;
        Ok(CutReading {
            reader: r,
            bounds,
            start_view,
            blast_point,
            cut_ms,
            part: Part::Arrays(Box::new(parts)),
        })
    }
}

/// A packed cut being read ([`CutResult::unpack_first`]).
pub struct CutReading {
    reader: Reader,
    bounds: Aabb,
    start_view: OrbitCamera,
    blast_point: Vec3,
    cut_ms: f64,
    part: Part,
}

enum Part {
    Arrays(Box<wire::FracturedParts>),
    Fragments(Box<Fractured>),
    Done(Box<(Fractured, Option<Model>)>),
    Taken,
}

impl CutReading {
    /// Reads and checks the next part (the fragments, then the model); returns whether all
    /// is read.
    ///
    /// # Errors
    /// A malformed input.
    pub fn read_next(&mut self) -> Result<bool, WireError> {
        self.part = match std::mem::replace(&mut self.part, Part::Taken) {
            Part::Arrays(parts) => Part::Fragments(Box::new(parts.assemble()?)),
            Part::Fragments(fractured) => {
                let r = &mut self.reader;
                let model = if r.bool("model")? {
                    Some(get_model(r)?)
                } else {
                    None
                };
                if !r.is_done() {
                    return Err(WireError("trailing data"));
                }
                Part::Done(Box::new((*fractured, model)))
            }
            done => done,
        };
        Ok(matches!(self.part, Part::Done(..)))
    }

    /// The cut, once [`CutReading::read_next`] said all is read.
    ///
    /// # Errors
    /// Called before that.
    pub fn finish(self) -> Result<CutResult, WireError> {
        let Part::Done(done) = self.part else {
            return Err(WireError("unfinished"));
        };
        let (fractured, model) = *done;
        Ok(CutResult {
            model,
            cut_model: CutModel {
                bounds: self.bounds,
                fractured,
                start_view: self.start_view,
                blast_point: self.blast_point,
            },
            cut_ms: self.cut_ms,
        })
    }
}

/// A bake to be made elsewhere ([`run_bake`]): the scene as a session shows it.
#[derive(Clone, Debug, PartialEq)]
pub struct BakeRequest {
    /// The model's name (for messages).
    pub name: String,
    /// Parameters, mode and units.
    pub settings: Settings,
    /// The blast point (world, m).
    pub blast: Vec3,
    /// The fragments.
    pub cut_model: CutModel,
}

impl BakeRequest {
    /// Packs the request, moving its arrays.
    pub fn pack(self) -> Packed {
        let mut w = Writer::default();
        put_bake_head(&mut w, &self.name, &self.settings, self.blast);
        let cut = CutResult {
            model: None,
            cut_model: self.cut_model,
            cut_ms: 0.0,
        }
        .pack();
        let mut packed = w.finish();
        packed.meta.extend(cut.meta);
        packed.sections.extend(cut.sections);
        packed
    }

    /// Reads what [`BakeRequest::pack`] wrote.
    ///
    /// # Errors
    /// A malformed input.
    pub fn unpack(packed: Packed) -> Result<Self, WireError> {
        let mut r = Reader::new(packed);
        let name = r.str("model name")?;
        let settings = wire::get_settings(&mut r)?;
        let blast = Vec3::new(r.f32("blast")?, r.f32("blast")?, r.f32("blast")?);
        if !blast.is_finite() {
            return Err(WireError("blast"));
        }
        let mut reading = CutResult::read_first(r)?;
        while !reading.read_next()? {}
        let cut = reading.finish()?;
        if cut.model.is_some() {
            return Err(WireError("a model in a bake"));
        }
        Ok(Self {
            name,
            settings,
            blast,
            cut_model: cut.cut_model,
        })
    }
}

/// What [`BakeRequest::pack`] writes before the cut.
fn put_bake_head(w: &mut Writer, name: &str, settings: &Settings, blast: Vec3) {
    w.str(name);
    wire::put_settings(w, settings);
    w.floats(&blast.to_array());
}

/// What [`CutResult::pack`] writes between the time and the fragments: the bounds, the start
/// view and the blast point.
fn put_cut_view(w: &mut Writer, bounds: &Aabb, c: &OrbitCamera, blast_point: Vec3) {
    w.floats(&bounds.min.to_array());
    w.floats(&bounds.max.to_array());
    w.floats(&c.target.to_array());
    w.floats(&[c.yaw, c.pitch, c.distance, c.fov_y]);
    w.floats(&blast_point.to_array());
}

/// Bakes what `request` holds as [`Session::bake`] bakes the session it came from: the same
/// bytes.
///
/// # Errors
/// Options out of range, or a scene that cannot be simulated with these settings.
pub fn run_bake(
    request: BakeRequest,
    opts: &BakeOptions,
) -> Result<(Vec<u8>, BakeStats), SessionError> {
    let BakeRequest {
        name,
        settings,
        blast,
        cut_model,
    } = request;
    let mut scene = Scene::from_cut_model(cut_model, &settings, &[BlastSpec::at(blast)])
        .map_err(|error| SessionError::Scene { name, error })?;
    bake::bake_glb_with_stats(&mut scene, opts).map_err(SessionError::Bake)
}

impl Session {
    /// What [`run_bake`] needs to bake this session as [`Session::bake`] would (the
    /// fragments are copied).
    pub fn request_bake(&self) -> BakeRequest {
        BakeRequest {
            name: self.model.name.clone(),
            settings: self.settings.clone(),
            blast: self.blast_point(),
            cut_model: CutModel {
                bounds: self.scene.bounds,
                fractured: self.scene.fractured.clone(),
                start_view: self.scene.start_view,
                blast_point: self.scene.default_blast,
            },
        }
    }

    /// [`Session::request_bake`] packed, from a borrow: the same words, with the cut copied
    /// once (into the sections) instead of cloned and then packed — the page's part of a bake.
    pub fn pack_bake(&self) -> Packed {
        let mut w = Writer::default();
        put_bake_head(&mut w, &self.model.name, &self.settings, self.blast_point());
        w.f64(0.0);
        let s = &self.scene;
        put_cut_view(&mut w, &s.bounds, &s.start_view, s.default_blast);
        wire::put_fractured_ref(&mut w, &s.fractured);
        w.bool(false);
        w.finish()
    }

    /// The request for loading a new model with the cut and settings in force.
    pub fn request_load(&self) -> CutRequest {
        CutRequest {
            cut: self.cut.clone(),
            settings: self.settings.clone(),
        }
    }

    /// The request [`Session::set_cut`] with `recut` would carry out.
    ///
    /// # Errors
    /// As [`Session::set_cut`].
    pub fn request_cut(
        &self,
        pieces: u32,
        seed: u32,
        use_parts: bool,
    ) -> Result<CutRequest, SessionError> {
        if !use_parts && !(1..=MAX_PIECES).contains(&pieces) {
            return Err(SessionError::Cut(FractureError::Pieces {
                requested: pieces,
                max: MAX_PIECES,
            }));
        }
        Ok(CutRequest {
            cut: FractureParams {
                pieces,
                seed: u64::from(seed),
                use_parts,
                ..self.cut.clone()
            },
            settings: self.settings.clone(),
        })
    }

    /// The request [`Session::set_units`] would carry out.
    pub fn request_units(&self, units: Units) -> CutRequest {
        CutRequest {
            cut: self.cut.clone(),
            settings: Settings {
                units,
                ..self.settings.clone()
            },
        }
    }

    /// The request [`Session::set_param`] would carry out when the value changes the cut (the
    /// shell thickness); `None` when it does not (set it in place then).
    ///
    /// # Errors
    /// As [`Session::set_param`]: an unknown name or a value out of range.
    pub fn request_param(
        &self,
        name: &str,
        value: f32,
    ) -> Result<Option<CutRequest>, SessionError> {
        let mut settings = self.settings.clone();
        settings
            .set(name, value, &self.scene.scale)
            .map_err(SessionError::Param)?;
        Ok(self.scene.needs_recut(&settings).then(|| CutRequest {
            cut: self.cut.clone(),
            settings,
        }))
    }

    /// The settings a cut for `request` is put in place with: what the cut depends on (the
    /// units, the shell thickness) from the request, the rest as the session holds it now, so
    /// that a parameter set while the cut was made elsewhere is kept. (With another mode the
    /// values mean other things: the request's, whole.)
    fn settings_for(&self, request: &CutRequest) -> Settings {
        let asked = &request.settings;
        if asked.mode != self.settings.mode {
            return asked.clone();
        }
        let mut params = self.settings.params.clone();
        params.thickness = asked.params.thickness;
        Settings {
            params,
            ..asked.clone()
        }
    }

    /// Puts a cut made elsewhere from `request` in place, as the action that asked for it
    /// would have: a new model or new units start from the default blast point and the start
    /// view; a re-cut keeps both. ([`Session::build_cut`] then [`Session::install_built`].)
    ///
    /// # Errors
    /// The result does not fit the request's settings; nothing changes then.
    pub fn install_cut(
        &mut self,
        request: &CutRequest,
        result: CutResult,
    ) -> Result<ModelInfo, SessionError> {
        let built = self.build_cut(request, result)?;
        Ok(self.install_built(request, built))
    }

    /// The first half of [`Session::install_cut`], which changes nothing: the scene of the
    /// cut, simulated with the request's settings (the browser does the halves in two tasks,
    /// so that neither holds the page for long).
    ///
    /// # Errors
    /// The result does not fit the request's settings.
    pub fn build_cut(
        &self,
        request: &CutRequest,
        result: CutResult,
    ) -> Result<BuiltCut, SessionError> {
        let settings = self.settings_for(request);
        let reframe = result.model.is_some() || settings.units != self.settings.units;
        let blasts = if reframe { Vec::new() } else { self.blasts() };
        let name = result
            .model
            .as_ref()
            .map_or_else(|| self.model.name.clone(), |m| m.name.clone());
        let scene = Scene::from_cut_model(result.cut_model, &settings, &blasts)
            .map_err(|error| SessionError::Scene { name, error })?;
        Ok(BuiltCut {
            model: result.model,
            scene,
            settings,
            cut_ms: result.cut_ms,
            reframe,
        })
    }

    /// The second half of [`Session::install_cut`]: puts what [`Session::build_cut`] made
    /// for `request` in place.
    pub fn install_built(&mut self, request: &CutRequest, built: BuiltCut) -> ModelInfo {
        if let Some(model) = built.model {
            self.model = model;
            self.revision.model += 1;
        }
        self.timing.cut_ms = built.cut_ms;
        self.cut = request.cut.clone();
        self.settings = built.settings;
        self.install(built.scene, built.reframe);
        self.model_info()
    }
}
