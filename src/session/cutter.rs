//! The loading worker's side of a cut: what it is asked to cut from ([`Job`]), and the model
//! it keeps per view for the next re-cut ([`Cutter`]). `src/web/worker.rs` only marshals
//! to and from these.

use super::offload::{run_cut, CutRequest, Source};
use super::wire::{Packed, WireError};
use super::{Clock, Model, SessionError};
use crate::model::Resources;

/// What a loading worker is asked to cut from, besides the request.
pub enum Job<'a> {
    /// A model the request does not hold: a file, the teapot, or one given here.
    Load(Source<'a>),
    /// The view's own model again: the one the request carries, or else the one this worker
    /// made last for the view.
    Recut,
}

impl<'a> Job<'a> {
    /// The job the page names `kind`: `"gltf"` (the file `name` with its `bytes` and
    /// `resources`), `"teapot"` or `"recut"`.
    ///
    /// # Errors
    /// Another kind.
    pub fn named(
        kind: &str,
        name: &'a str,
        bytes: &'a [u8],
        resources: &'a dyn Resources,
    ) -> Result<Self, CutError> {
        match kind {
            "gltf" => Ok(Job::Load(Source::Gltf {
                name,
                bytes,
                resources,
            })),
            "teapot" => Ok(Job::Load(Source::Teapot)),
            "recut" => Ok(Job::Recut),
            other => Err(CutError::Kind(other.to_owned())),
        }
    }
}

/// Why a loading worker's cut failed.
#[derive(Debug)]
pub enum CutError {
    /// The packed request does not read.
    Request(WireError),
    /// A re-cut sent without its model, for a view this worker holds none for.
    NoModel,
    /// The load or the cut failed.
    Session(SessionError),
    /// A job of no known kind.
    Kind(String),
}

impl std::fmt::Display for CutError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Request(e) => write!(f, "{e}"),
            Self::NoModel => write!(f, "the loading worker holds no model for this view"),
            Self::Session(e) => write!(f, "{e}"),
            Self::Kind(k) => write!(f, "unknown cut kind \"{k}\""),
        }
    }
}

/// A loading worker's state: the model it made last for each view (a slot, the page's number
/// for the view), so that a re-cut needs no model sent over.
#[derive(Default)]
pub struct Cutter {
    models: std::collections::HashMap<u32, Model>,
}

impl Cutter {
    /// Whether the worker holds a model for `slot`.
    pub fn has_model(&self, slot: u32) -> bool {
        self.models.contains_key(&slot)
    }

    /// Forgets the model of `slot` (its view is gone).
    pub fn forget(&mut self, slot: u32) {
        self.models.remove(&slot);
    }

    /// Carries out the packed [`CutRequest`] `packed` for view `slot` from `job`, keeps the
    /// model for the view's next re-cut, and returns the packed [`CutResult`]; `progress`
    /// hears the fraction done, once per percent at most (in the browser each is a message
    /// to the page).
    ///
    /// # Errors
    /// A malformed request, a re-cut with no model, or a load or cut that fails.
    pub fn cut(
        &mut self,
        slot: u32,
        packed: Packed,
        job: Job<'_>,
        clock: Clock,
        progress: &mut dyn FnMut(f32),
    ) -> Result<Packed, CutError> {
        let (request, sent) = CutRequest::unpack(packed).map_err(CutError::Request)?;
        let source = match job {
            Job::Load(source) => source,
            Job::Recut => {
                let m = sent.or_else(|| self.models.remove(&slot));
                Source::Model(Box::new(m.ok_or(CutError::NoModel)?))
            }
        };
        let keep = match &source {
            Source::Model(m) => Some((**m).clone()),
            _ => None,
        };
        let mut last = -1.0f32;
        let mut tell = |f: f32| {
            if f >= 1.0 || f - last >= 0.01 {
                last = f;
                progress(f);
            }
        };
        let result = run_cut(&request, source, clock, &mut tell).map_err(CutError::Session)?;
        if let Some(m) = result.model.clone().or(keep) {
            self.models.insert(slot, m);
        }
        Ok(result.pack())
    }
}
