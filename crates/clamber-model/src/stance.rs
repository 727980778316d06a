//! Stances (which limb is on which hold) and limb sets.

use crate::robot::NUM_LIMBS;
use crate::{HoldId, ModelError, Terrain};
use serde::{Deserialize, Serialize};

/// An assignment of holds to limbs: entry `i` is limb `i`'s hold, or `None` for a free limb.
///
/// Serialised as an array of hold ids and `null`s, e.g. `[0, 1, null, 3]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(transparent)]
pub struct Stance(pub [Option<HoldId>; NUM_LIMBS]);

/// Hashes the four entries as two words, a free limb as `u32::MAX` (equal stances hash equally; a hold with that
/// id only collides, and equality tells them apart). Stances are the planners' map keys, hashed millions of
/// times a run, and the derived hash fed the hasher entry by entry: 5% of a Fuzzy-MSP run on paper-3's
/// instruction count (callgrind).
impl std::hash::Hash for Stance {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        let w = |h: Option<HoldId>| h.map_or(u32::MAX, |h| h.0) as u64;
        state.write_u64(w(self.0[0]) | (w(self.0[1]) << 32));
        state.write_u64(w(self.0[2]) | (w(self.0[3]) << 32));
    }
}

impl<'de> Deserialize<'de> for Stance {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Stance, D::Error> {
        crate::serde_arrays::array(d).map(Stance)
    }
}

impl Stance {
    /// A stance from raw ids (`None` for a free limb).
    pub fn new(holds: [Option<u32>; NUM_LIMBS]) -> Stance {
        Stance(holds.map(|h| h.map(HoldId)))
    }
    /// A stance from raw ids, usable in constants.
    pub const fn new_const(holds: [Option<u32>; NUM_LIMBS]) -> Stance {
        let mut out = [None; NUM_LIMBS];
        let mut i = 0;
        while i < NUM_LIMBS {
            if let Some(h) = holds[i] {
                out[i] = Some(HoldId(h));
            }
            i += 1;
        }
        Stance(out)
    }
    /// Limb `limb`'s hold.
    pub fn hold(&self, limb: usize) -> Option<HoldId> {
        self.0[limb]
    }
    /// Number of limbs on holds.
    pub fn num_holds(&self) -> usize {
        self.0.iter().filter(|h| h.is_some()).count()
    }
    /// The limbs that are on holds.
    pub fn limbs(&self) -> LimbSet {
        LimbSet::from_fn(|i| self.0[i].is_some())
    }
    /// The one free limb of a 3-hold stance (`None` otherwise).
    pub fn free_limb(&self) -> Option<usize> {
        if self.num_holds() == NUM_LIMBS - 1 { self.0.iter().position(Option::is_none) } else { None }
    }
    /// This stance with limb `limb` released.
    pub fn release(&self, limb: usize) -> Stance {
        let mut s = *self;
        s.0[limb] = None;
        s
    }
    /// This stance with limb `limb` placed on `hold`.
    pub fn grasp(&self, limb: usize, hold: HoldId) -> Stance {
        let mut s = *self;
        s.0[limb] = Some(hold);
        s
    }
    /// Whether `hold` is used by some limb.
    pub fn uses(&self, hold: HoldId) -> bool {
        self.0.contains(&Some(hold))
    }

    /// Checks the stance against a terrain: 3 or 4 holds, all existing, none used twice.
    /// `field` names the stance in errors (e.g. `start.stance`).
    pub fn validate(&self, terrain: &Terrain, context: &str, field: &str) -> Result<(), ModelError> {
        let n = self.num_holds();
        if n < NUM_LIMBS - 1 {
            return Err(ModelError::invalid(context, field, format!("a stance needs 3 or 4 holds, got {n}")));
        }
        for (i, h) in self.0.iter().enumerate() {
            let Some(h) = h else { continue };
            if !terrain.contains(*h) {
                return Err(ModelError::invalid(context, format!("{field}[{i}]"), format!("no hold with id {h}")));
            }
            if let Some(j) = self.0[..i].iter().position(|o| *o == Some(*h)) {
                return Err(ModelError::invalid(
                    context,
                    format!("{field}[{i}]"),
                    format!("hold {h} is already used by limb {j}"),
                ));
            }
        }
        Ok(())
    }
}

impl std::fmt::Display for Stance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "[")?;
        for (i, h) in self.0.iter().enumerate() {
            if i > 0 {
                write!(f, ", ")?;
            }
            match h {
                Some(h) => write!(f, "{h}")?,
                None => write!(f, "-")?,
            }
        }
        write!(f, "]")
    }
}

/// The first grasp along `stances` (a plan's stances in order) that takes the hold its limb released last,
/// as the limb and the hold; `None` when every grasp takes another hold. A released limb must grasp a
/// different hold (docs/model.md section 5): re-grasping the hold just released is no step.
pub fn first_regrasp(stances: impl IntoIterator<Item = Stance>) -> Option<(usize, HoldId)> {
    let mut released: [Option<HoldId>; NUM_LIMBS] = [None; NUM_LIMBS];
    let mut stances = stances.into_iter();
    let mut before = stances.next()?;
    for after in stances {
        for (limb, last) in released.iter_mut().enumerate() {
            match (before.hold(limb), after.hold(limb)) {
                (Some(h), None) => *last = Some(h),
                (None, Some(h)) if *last == Some(h) => return Some((limb, h)),
                _ => {}
            }
        }
        before = after;
    }
    None
}

/// A set of limbs, as a bit mask (bit `i` = limb `i`). Used for support sets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct LimbSet(pub u8);

impl LimbSet {
    /// All limbs.
    pub const ALL: LimbSet = LimbSet((1 << NUM_LIMBS) - 1);
    /// The set of limbs `i` for which `f(i)` holds.
    pub fn from_fn(f: impl Fn(usize) -> bool) -> LimbSet {
        LimbSet((0..NUM_LIMBS).filter(|&i| f(i)).fold(0, |m, i| m | (1 << i)))
    }
    /// Whether limb `i` is in the set.
    pub fn contains(self, i: usize) -> bool {
        self.0 & (1 << i) != 0
    }
    /// The set without limb `i`.
    pub fn without(self, i: usize) -> LimbSet {
        LimbSet(self.0 & !(1 << i))
    }
    /// The set with limb `i` added.
    pub fn with(self, i: usize) -> LimbSet {
        LimbSet(self.0 | (1 << i))
    }
    /// Number of limbs in the set.
    pub fn len(self) -> usize {
        self.0.count_ones() as usize
    }
    /// Whether the set is empty.
    pub fn is_empty(self) -> bool {
        self.0 == 0
    }
    /// The limbs in increasing order.
    pub fn iter(self) -> impl Iterator<Item = usize> {
        (0..NUM_LIMBS).filter(move |&i| self.contains(i))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_grasp_of_the_hold_just_released_is_found() {
        let four = Stance::new([Some(0), Some(1), Some(2), Some(3)]);
        let three = four.release(3);
        // Releasing hold 3 and grasping hold 4: a step. Grasping hold 3 again: none.
        let other_hold = three.grasp(3, HoldId(4));
        assert_eq!(first_regrasp([four, three, other_hold]), None);
        assert_eq!(first_regrasp([four, three, four]), Some((3, HoldId(3))));
        // A repeated stance (a plan's first motion through its start stance) changes nothing.
        assert_eq!(first_regrasp([four, four, three, four]), Some((3, HoldId(3))));
        // Limb 3 may come back to hold 3 once it has released another hold since.
        assert_eq!(first_regrasp([four, three, other_hold, three, four]), None);
        // Each limb keeps its own last release.
        assert_eq!(first_regrasp([four, three, other_hold, other_hold.release(2), other_hold]), Some((2, HoldId(2))));
        assert_eq!(first_regrasp(std::iter::empty()), None);
    }
}
