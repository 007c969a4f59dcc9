//! A cut from the loading worker, taken in by the page a slice at a time: its sections are
//! copied in (`section`, `append`, yielding between slices), read and checked a part at a
//! time (`check`), simulated (`Session::build_staged`) and put in place
//! (`Session::install_staged`), each step a task of its own, so that a million-triangle cut
//! (about 200 MB, a quarter of a second when copied in one go) never holds the page's thread
//! for long.

use super::wire::Packed;
use super::{BuiltCut, CutReading, CutRequest, CutResult, ModelInfo, Session, SessionError};

/// What the page has taken in of one cut so far.
#[derive(Default)]
pub struct CutStage {
    packed: Packed,
    /// The cut being read from `packed`, then read in full ([`CutStage::check`]).
    reading: Option<CutReading>,
    checked: Option<CutResult>,
    /// The cut simulated ([`Session::build_staged`]).
    built: Option<BuiltCut>,
}

impl CutStage {
    /// A stage holding `meta` and no section yet.
    pub fn new(meta: &[u8]) -> Self {
        Self {
            packed: Packed {
                meta: meta.to_vec(),
                sections: Vec::new(),
            },
            ..Self::default()
        }
    }

    /// Starts the next section, of `len` words (reserved, at most 2²⁸; a wrong length is
    /// found when the stage is checked).
    pub fn section(&mut self, len: u32) {
        self.packed
            .sections
            .push(Vec::with_capacity((len as usize).min(1 << 28)));
    }

    /// Appends `words` to the section last started.
    pub fn append(&mut self, words: &[u32]) {
        if let Some(s) = self.packed.sections.last_mut() {
            s.extend_from_slice(words);
        }
    }

    /// Reads and checks the next part of the cut (the arrays, the fragments, the model);
    /// returns whether it is all read.
    ///
    /// # Errors
    /// A malformed cut.
    pub fn check(&mut self) -> Result<bool, SessionError> {
        if self.checked.is_some() {
            return Ok(true);
        }
        let Some(mut reading) = self.reading.take() else {
            let packed = std::mem::take(&mut self.packed);
            self.reading = Some(CutResult::unpack_first(packed).map_err(SessionError::Malformed)?);
            return Ok(false);
        };
        if reading.read_next().map_err(SessionError::Malformed)? {
            self.checked = Some(reading.finish().map_err(SessionError::Malformed)?);
            return Ok(true);
        }
        self.reading = Some(reading);
        Ok(false)
    }
}

impl Session {
    /// Simulates the cut in `stage` for `request`, checking what is not checked yet, and
    /// changes nothing else ([`Session::build_cut`]).
    ///
    /// # Errors
    /// A malformed cut, or one that does not fit the request's settings.
    pub fn build_staged(
        &self,
        request: &CutRequest,
        stage: &mut CutStage,
    ) -> Result<(), SessionError> {
        if stage.built.is_some() {
            return Ok(());
        }
        while !stage.check()? {}
        let result = stage
            .checked
            .take()
            .ok_or(SessionError::Malformed(super::wire::WireError("unchecked")))?;
        stage.built = Some(self.build_cut(request, result)?);
        Ok(())
    }

    /// Puts the cut in `stage` in place for `request`, as the action done here would have
    /// (building it first if [`Session::build_staged`] did not).
    ///
    /// # Errors
    /// As [`Session::build_staged`]; the scene is unchanged then.
    pub fn install_staged(
        &mut self,
        request: &CutRequest,
        mut stage: CutStage,
    ) -> Result<ModelInfo, SessionError> {
        self.build_staged(request, &mut stage)?;
        let built = stage
            .built
            .ok_or(SessionError::Malformed(super::wire::WireError("unbuilt")))?;
        Ok(self.install_built(request, built))
    }
}
