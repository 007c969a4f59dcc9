//! A simulation's state on the wire ([`Checkpoint`]): what a copy stepped on another thread
//! hands back, whole (with every blast's field) or its motion alone. Every array's length is
//! checked against the fragment count the checkpoint claims, and a state or flag out of
//! range is refused; the simulation's own [`crate::sim::Simulation::restore`] then checks the
//! counts against itself and refuses a non-finite position.

use glam::{Quat, Vec3};

use super::{Reader, WireError, Writer};
use crate::sim::{Checkpoint, FragmentState};

/// Writes `c`, moving its arrays.
pub fn put_checkpoint(w: &mut Writer, c: Checkpoint) {
    let Checkpoint {
        steps,
        position,
        velocity,
        rotation,
        omega,
        state,
        wake_time,
        push,
        peak_y,
        turned,
        reach,
        launch,
        grounded,
        speeds,
        field_steps,
    } = c;
    w.u64(steps);
    w.array(position);
    w.array(velocity);
    w.array(rotation);
    w.array(omega);
    w.array(state.into_iter().map(|s| s as u32).collect::<Vec<u32>>());
    w.array(wake_time);
    w.array(push);
    w.array(peak_y);
    w.array(turned);
    w.array(reach);
    w.array(launch);
    w.array(grounded.into_iter().map(u32::from).collect::<Vec<u32>>());
    w.len(speeds.len());
    for (speed, steps) in speeds.into_iter().zip(field_steps) {
        w.u64(steps);
        w.array(speed);
    }
}

/// Reads what [`put_checkpoint`] wrote.
///
/// # Errors
/// A truncated input, arrays of different lengths, or a state or flag out of range.
pub fn get_checkpoint(r: &mut Reader) -> Result<Checkpoint, WireError> {
    let steps = r.u64("steps")?;
    let position: Vec<Vec3> = r.array("positions")?;
    let n = position.len();
    let sized = |what: &'static str, len: usize| {
        if len == n {
            Ok(())
        } else {
            Err(WireError(what))
        }
    };
    let velocity: Vec<Vec3> = r.array("velocities")?;
    sized("velocities", velocity.len())?;
    let rotation: Vec<Quat> = r.array("rotations")?;
    sized("rotations", rotation.len())?;
    let omega: Vec<Vec3> = r.array("spins")?;
    sized("spins", omega.len())?;
    let state = r
        .array::<u32>("states")?
        .into_iter()
        .map(|s| match s {
            0 => Ok(FragmentState::Still),
            1 => Ok(FragmentState::Moving),
            2 => Ok(FragmentState::Resting),
            _ => Err(WireError("states")),
        })
        .collect::<Result<Vec<_>, _>>()?;
    sized("states", state.len())?;
    let wake_time: Vec<f32> = r.array("wake times")?;
    sized("wake times", wake_time.len())?;
    let push: Vec<Vec3> = r.array("pushes")?;
    sized("pushes", push.len())?;
    let peak_y: Vec<f32> = r.array("peaks")?;
    sized("peaks", peak_y.len())?;
    let turned: Vec<f32> = r.array("turns")?;
    sized("turns", turned.len())?;
    let reach: Vec<f32> = r.array("reaches")?;
    sized("reaches", reach.len())?;
    let launch: Vec<Vec3> = r.array("launches")?;
    sized("launches", launch.len())?;
    let grounded = r
        .array::<u32>("ground flags")?
        .into_iter()
        .map(|g| match g {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err(WireError("ground flags")),
        })
        .collect::<Result<Vec<_>, _>>()?;
    sized("ground flags", grounded.len())?;
    let fields = r.count("fields")?;
    let mut speeds = Vec::with_capacity(fields.min(64));
    let mut field_steps = Vec::with_capacity(fields.min(64));
    for _ in 0..fields {
        field_steps.push(r.u64("field steps")?);
        speeds.push(r.array("speeds")?);
    }
    Ok(Checkpoint {
        steps,
        position,
        velocity,
        rotation,
        omega,
        state,
        wake_time,
        push,
        peak_y,
        turned,
        reach,
        launch,
        grounded,
        speeds,
        field_steps,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scene::Scene;

    fn stepped() -> crate::sim::Simulation {
        let mut scene = Scene::with_defaults(&crate::model::teapot_default()).unwrap();
        for _ in 0..40 {
            scene.sim.step();
        }
        scene.sim
    }

    fn round_trip(c: &Checkpoint) -> Result<Checkpoint, WireError> {
        let mut w = Writer::default();
        put_checkpoint(&mut w, c.clone());
        let mut r = Reader::new(w.finish());
        let back = get_checkpoint(&mut r)?;
        assert!(r.is_done());
        Ok(back)
    }

    #[test]
    fn whole_and_motion_checkpoints_come_back_equal() {
        let sim = stepped();
        for c in [sim.checkpoint(), sim.motion_checkpoint()] {
            assert_eq!(round_trip(&c).unwrap(), c);
        }
    }

    #[test]
    fn a_damaged_checkpoint_is_refused() {
        let sim = stepped();
        let mut w = Writer::default();
        put_checkpoint(&mut w, sim.checkpoint());
        let packed = w.finish();
        // A state out of range, arrays of different lengths, a section missing.
        let mut bad_state = packed.clone();
        bad_state.sections[4][0] = 7;
        let mut short = packed.clone();
        short.sections[2].pop();
        let mut missing = packed;
        missing.sections.pop();
        for p in [bad_state, short, missing] {
            assert!(get_checkpoint(&mut Reader::new(p)).is_err());
        }
    }
}
