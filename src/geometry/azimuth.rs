//! Equal azimuth sectors about an axis, holding the indices of mesh faces by the sector of
//! their centroid, so that a search near an azimuth visits the faces there only: the guiding
//! surface's faces about the cage axis ([`super::land_faces`]) and a pocket's faces about the
//! pocket axis ([`crate::wear::map`]).
//!
//! A point's azimuth is the angle `atan2(second, first)` of its two components across the
//! axis (from the first axis towards the second), taken into `[0, 2 pi)`; sector `i` of `n`
//! holds the azimuths in `[2 pi i / n, 2 pi (i + 1) / n)`.

use std::f64::consts::PI;

/// `count` equal sectors of a turn about an axis and the indices (faces) put in each.
#[derive(Debug, Clone)]
pub struct Sectors {
    members: Vec<Vec<u32>>,
}

impl Sectors {
    /// `count` empty sectors (at least one).
    pub fn new(count: usize) -> Self {
        Self {
            members: vec![Vec::new(); count.max(1)],
        }
    }

    /// How many sectors make the turn.
    pub fn count(&self) -> usize {
        self.members.len()
    }

    /// The sector of the point whose components across the axis are `first` and `second`
    /// (any length, m): `floor(n atan2(second, first) / (2 pi))` with the angle in
    /// `[0, 2 pi)`, at most `n - 1` (an angle that rounds up to a whole turn).
    #[inline]
    pub fn of(&self, first: f64, second: f64) -> usize {
        let count = self.count();
        let turn = second.atan2(first).rem_euclid(2.0 * PI) / (2.0 * PI);
        ((turn * count as f64) as usize).min(count - 1)
    }

    /// Put `index` in the sector of the point `(first, second)` ([`Sectors::of`]).
    pub fn insert(&mut self, index: u32, first: f64, second: f64) {
        let sector = self.of(first, second);
        self.members[sector].push(index);
    }

    /// How many sectors an `angle` (rad, not negative) spans, rounded up:
    /// `ceil(n angle / (2 pi))`.
    #[inline]
    pub fn spanned(&self, angle: f64) -> i64 {
        (angle / (2.0 * PI) * self.count() as f64).ceil() as i64
    }

    /// The sectors `middle + k` (taken modulo the count) for `k` from `-below` to `above`, in
    /// that order, each its indices in the order they were put in. A run of more than `count`
    /// sectors visits some twice: the callers cap it.
    #[inline]
    pub fn runs_around(
        &self,
        middle: i64,
        below: i64,
        above: i64,
    ) -> impl Iterator<Item = &[u32]> + Clone + '_ {
        let count = self.count() as i64;
        (-below..=above)
            .map(move |k| self.members[(middle + k).rem_euclid(count) as usize].as_slice())
    }

    /// The indices of [`Sectors::runs_around`], one after another.
    #[inline]
    pub fn members_around(
        &self,
        middle: i64,
        below: i64,
        above: i64,
    ) -> impl Iterator<Item = u32> + Clone + '_ {
        self.runs_around(middle, below, above)
            .flat_map(|run| run.iter().copied())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Azimuths from the first axis towards the second: a quarter turn is sector n/4, just
    /// below the first axis the last sector; the run about sector 0 wraps round.
    #[test]
    fn sectors_of_points_and_runs_around_one() {
        let mut sectors = Sectors::new(8);
        assert_eq!(sectors.of(1.0, 0.0), 0);
        assert_eq!(sectors.of(0.0, 2.0), 2);
        assert_eq!(sectors.of(-1.0, 0.0), 4);
        assert_eq!(sectors.of(1.0, -1e-300), 7);
        for (i, angle) in [0.1f64, 1.0, 3.0, 6.0].iter().enumerate() {
            sectors.insert(i as u32, angle.cos(), angle.sin());
        }
        assert_eq!(sectors.spanned(2.0 * PI / 8.0 * 1.5), 2);
        let around_zero: Vec<u32> = sectors.members_around(0, 1, 1).collect();
        assert_eq!(around_zero, vec![3, 0, 1]);
        let all: Vec<u32> = sectors.members_around(0, 0, 7).collect();
        assert_eq!(all, vec![0, 1, 2, 3]);
    }
}
