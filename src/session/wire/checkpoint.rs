//! A simulation on the wire: what its fragments are made of ([`Bodies`], what a copy stepped
//! on another thread is built from) and its state ([`Checkpoint`]): what the copy hands back,
//! whole (with every blast's field) or its motion alone. Every array's length is
//! checked against the fragment count the checkpoint claims, and a state or flag out of
//! range is refused; the simulation's own [`crate::sim::Simulation::restore`] then checks the
//! counts against itself and refuses a non-finite position.

use bytemuck::Pod;
use glam::{Quat, Vec3};

use super::{Reader, WireError, Writer};
use crate::sim::{Bodies, Checkpoint, FragmentState};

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
    // The fields in the order written (a struct literal evaluates its fields in order).
    let mut c = Checkpoint {
        steps,
        velocity: sized(r, "velocities", n)?,
        rotation: sized::<Quat>(r, "rotations", n)?,
        omega: sized(r, "spins", n)?,
        state: coded(r, "states", n, |s| match s {
            0 => Some(FragmentState::Still),
            1 => Some(FragmentState::Moving),
            2 => Some(FragmentState::Resting),
            _ => None,
        })?,
        wake_time: sized(r, "wake times", n)?,
        push: sized(r, "pushes", n)?,
        peak_y: sized(r, "peaks", n)?,
        turned: sized(r, "turns", n)?,
        reach: sized(r, "reaches", n)?,
        launch: sized(r, "launches", n)?,
        grounded: coded(r, "ground flags", n, |g| match g {
            0 => Some(false),
            1 => Some(true),
            _ => None,
        })?,
        position,
        speeds: Vec::new(),
        field_steps: Vec::new(),
    };
    for _ in 0..r.count("fields")? {
        c.field_steps.push(r.u64("field steps")?);
        c.speeds.push(r.array("speeds")?);
    }
    Ok(c)
}

/// Writes `b`, moving its arrays.
pub fn put_bodies(w: &mut Writer, b: Bodies) {
    w.array(b.area);
    w.array(b.centre);
    w.array(b.normal);
    w.array(b.point_start);
    w.array(b.points);
}

/// Reads what [`put_bodies`] wrote; whether the arrays fit together is
/// [`crate::sim::Simulation::from_bodies`]'s to check.
///
/// # Errors
/// A truncated input, or per-fragment arrays of different lengths.
pub fn get_bodies(r: &mut Reader) -> Result<Bodies, WireError> {
    let area: Vec<f32> = r.array("areas")?;
    let n = area.len();
    Ok(Bodies {
        area,
        centre: sized(r, "centres", n)?,
        normal: sized(r, "normals", n)?,
        point_start: sized(r, "point runs", n + 1)?,
        points: r.array("points")?,
    })
}

/// An array of `n` plain values.
fn sized<T: Pod>(r: &mut Reader, what: &'static str, n: usize) -> Result<Vec<T>, WireError> {
    let v: Vec<T> = r.array(what)?;
    if v.len() == n {
        Ok(v)
    } else {
        Err(WireError(what))
    }
}

/// An array of `n` values written as `u32` codes, each decoded by `decode` (`None`: out of
/// range).
fn coded<T>(
    r: &mut Reader,
    what: &'static str,
    n: usize,
    decode: impl Fn(u32) -> Option<T>,
) -> Result<Vec<T>, WireError> {
    sized::<u32>(r, what, n)?
        .into_iter()
        .map(|code| decode(code).ok_or(WireError(what)))
        .collect()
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
    fn bodies_come_back_equal_and_damaged_ones_are_refused() {
        let b = stepped().bodies();
        assert!(b.len() > 10);
        let mut w = Writer::default();
        put_bodies(&mut w, b.clone());
        let packed = w.finish();
        let mut r = Reader::new(packed.clone());
        assert_eq!(get_bodies(&mut r).unwrap(), b);
        assert!(r.is_done());
        let mut short = packed.clone();
        short.sections[1].pop();
        let mut missing = packed;
        missing.sections.truncate(3);
        for p in [short, missing] {
            assert!(get_bodies(&mut Reader::new(p)).is_err());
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
