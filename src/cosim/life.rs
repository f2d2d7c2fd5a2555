//! The verdicts on the cage's life: each criterion of `[cosim.life]` reached within an epoch
//! (its time interpolated linearly within the epoch's step), or extrapolated from its trend
//! over recent epochs.
//!
//! When the run ends before a criterion is reached, each criterion's quantity (a clearance, a
//! depth, a volume, a wall thickness) is fitted by a straight line against wear time over the
//! recent epochs (least squares), and the life is where the line meets the limit. A step-wise
//! quantity such as the deepest vertex can stand still between two epochs while it grows
//! over several; the last epoch's difference would then read a zero rate and drop the
//! criterion, a trend does not. The interval comes from the fit's slope: its 95 % Student-t
//! band, `b +- t s_b`, where `s_b^2 = sum r^2 / ((m - 2) sum (h - h_mean)^2)` (Montgomery &
//! Runger, *Applied Statistics and Probability for Engineers*, 6th ed., §11-4, the standard
//! error of a regression slope).

use super::{EpochRecord, Life, Progress, cycle_hours, pocket_clearance};
use crate::model::Model;
use statrs::distribution::{ContinuousCDF, StudentsT};

/// A straight line `value = at_end + per_hour (h - end_hours)` fitted over recent epochs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Trend {
    /// The hours of the last point and the line's value there.
    pub end_hours: f64,
    pub at_end: f64,
    /// The slope, per hour, and its standard error.
    pub per_hour: f64,
    pub per_hour_sd: f64,
    /// Points fitted.
    pub points: usize,
}

/// The epochs a trend is fitted over: the later half of them, at least 3 (all when fewer).
pub fn recent(count: usize) -> std::ops::Range<usize> {
    let m = count.div_ceil(2).max(3).min(count);
    count - m..count
}

/// The least-squares line through `points` `(hours, value)`; `None` for fewer than two
/// points or points all at one time.
pub fn trend(points: &[(f64, f64)]) -> Option<Trend> {
    let m = points.len();
    if m < 2 {
        return None;
    }
    let n = m as f64;
    let h_mean = points.iter().map(|p| p.0).sum::<f64>() / n;
    let v_mean = points.iter().map(|p| p.1).sum::<f64>() / n;
    let shh: f64 = points.iter().map(|p| (p.0 - h_mean).powi(2)).sum();
    if shh <= 0.0 {
        return None;
    }
    let shv: f64 = points.iter().map(|p| (p.0 - h_mean) * (p.1 - v_mean)).sum();
    let b = shv / shh;
    let a = v_mean - b * h_mean;
    let residuals: f64 = points.iter().map(|p| (p.1 - a - b * p.0).powi(2)).sum();
    let sd = if m > 2 {
        (residuals / ((n - 2.0) * shh)).sqrt()
    } else {
        0.0
    };
    let end_hours = points[m - 1].0;
    Some(Trend {
        end_hours,
        at_end: a + b * end_hours,
        per_hour: b,
        per_hour_sd: sd,
        points: m,
    })
}

/// Where a criterion's trend reaches `limit`, hours: the line's crossing and the 95 % band's
/// (the earlier from the steeper slope, the later from the shallower; `None` when the
/// shallower does not rise). `None` when the trend does not rise towards the limit.
pub fn crossing(trend: &Trend, limit: f64) -> Option<(f64, f64, Option<f64>)> {
    let left = limit - trend.at_end;
    if trend.per_hour <= 0.0 {
        return None;
    }
    let at = |slope: f64| trend.end_hours + left.max(0.0) / slope;
    let t = if trend.points > 2 {
        StudentsT::new(0.0, 1.0, (trend.points - 2) as f64)
            .map(|d| d.inverse_cdf(0.975))
            .unwrap_or(f64::INFINITY)
    } else {
        0.0
    };
    let steep = trend.per_hour + t * trend.per_hour_sd;
    let shallow = trend.per_hour - t * trend.per_hour_sd;
    Some((
        at(trend.per_hour),
        at(steep),
        (shallow > 0.0).then(|| at(shallow)),
    ))
}

/// After an epoch: each criterion its step crossed is recorded with its time, interpolated
/// linearly within the step. When one was, the run is finished: the life is the earliest
/// crossing, and the criteria not reached are extrapolated from their trends (where the cage
/// would have reached them).
pub fn check_life(model: &Model, progress: &mut Progress) {
    let life = &model.cosim.life;
    let Some(last) = progress.records.last() else {
        return;
    };
    let clearance_now = progress
        .surfaces
        .pockets
        .iter()
        .map(|m| pocket_clearance(model, m))
        .fold(f64::NAN, f64::max);
    let previous = progress.records.iter().rev().nth(1);
    let previous_depth = previous.map_or(0.0, EpochRecord::deepest_wear_m);
    let previous_volume = previous.map_or(0.0, |r| r.cage_worn_volume_m3);
    // A thinning wall crosses its limit downwards: the same rule on the negated values.
    let previous_wall = previous.map_or(last.min_wall_thickness_m + f64::MIN_POSITIVE, |r| {
        r.min_wall_thickness_m
    });
    let (h0, h1) = (last.start_hours, last.end_hours);
    let cross = |before: f64, after: f64, limit: f64| -> Option<f64> {
        (after >= limit && after > before)
            .then(|| h0 + (h1 - h0) * ((limit - before) / (after - before)).clamp(0.0, 1.0))
    };
    let mut reached: Vec<(&str, Option<f64>)> = Vec::new();
    if let Some(limit) = life.pocket_clearance_limit_mm {
        let h = cross(last.pocket_clearance_max_m, clearance_now, limit * 1e-3);
        reached.push(("pocket clearance limit", h));
    }
    if let Some(limit) = life.max_wear_depth_mm {
        let h = cross(previous_depth, last.deepest_wear_m(), limit * 1e-3);
        reached.push(("maximum wear depth", h));
    }
    if let Some(limit) = life.lubricant_volume_budget_mm3 {
        let h = cross(previous_volume, last.cage_worn_volume_m3, limit * 1e-9);
        reached.push(("lubricant volume budget", h));
    }
    if let Some(limit) = life.min_wall_thickness_mm {
        let h = cross(-previous_wall, -last.min_wall_thickness_m, -limit * 1e-3);
        reached.push(("minimum wall thickness", h));
    }
    let cycle = cycle_hours(model);
    let epoch = last.epoch;
    for (name, hours) in reached {
        let Some(hours) = hours else { continue };
        if progress.criteria.iter().any(|c| c.criterion == name) {
            continue;
        }
        progress.criteria.push(Life {
            criterion: name.to_string(),
            hours,
            cycles: hours / cycle,
            epoch: Some(epoch),
            extrapolated: false,
            trend_epochs: None,
            hours_low: None,
            hours_high: None,
        });
    }
    if !progress.criteria.is_empty() {
        progress.life = earliest(&progress.criteria);
        extrapolate_rest(model, progress);
        progress.finished = true;
    }
}

/// The duty cycle (or the epoch limit) ended before any criterion: each is extrapolated from
/// its trend over the recent epochs, the earliest crossing the life, with its 95 % interval.
pub fn finish_extrapolated(model: &Model, progress: &mut Progress) {
    progress.finished = true;
    extrapolate_rest(model, progress);
    progress.life = earliest(&progress.criteria);
}

/// The earliest crossing, reached ones first.
fn earliest(criteria: &[Life]) -> Option<Life> {
    criteria
        .iter()
        .min_by(|a, b| {
            a.extrapolated
                .cmp(&b.extrapolated)
                .then(a.hours.total_cmp(&b.hours))
        })
        .cloned()
}

/// Every criterion not yet reached, extrapolated from its trend over the recent epochs (none
/// for a criterion whose trend does not rise towards its limit).
fn extrapolate_rest(model: &Model, progress: &mut Progress) {
    let limits = &model.cosim.life;
    let recent = &progress.records[recent(progress.records.len())];
    // Each criterion: its quantity per epoch (rising towards the limit) and the limit.
    let mut criteria: Vec<(&str, Vec<(f64, f64)>, f64)> = Vec::new();
    if let Some(limit) = limits.pocket_clearance_limit_mm {
        // Measured at each epoch's start, before its removal.
        let points = recent
            .iter()
            .map(|r| (r.start_hours, r.pocket_clearance_max_m));
        criteria.push(("pocket clearance limit", points.collect(), limit * 1e-3));
    }
    if let Some(limit) = limits.max_wear_depth_mm {
        let points = recent.iter().map(|r| (r.end_hours, r.deepest_wear_m()));
        criteria.push(("maximum wear depth", points.collect(), limit * 1e-3));
    }
    if let Some(limit) = limits.lubricant_volume_budget_mm3 {
        let points = recent.iter().map(|r| (r.end_hours, r.cage_worn_volume_m3));
        criteria.push(("lubricant volume budget", points.collect(), limit * 1e-9));
    }
    if let Some(limit) = limits.min_wall_thickness_mm {
        // A thinning wall: the negated thickness rises towards the negated limit.
        let points = recent
            .iter()
            .map(|r| (r.end_hours, -r.min_wall_thickness_m));
        criteria.push(("minimum wall thickness", points.collect(), -limit * 1e-3));
    }
    let cycle = cycle_hours(model);
    for (name, points, limit) in criteria {
        if progress.criteria.iter().any(|c| c.criterion == name) {
            continue;
        }
        let Some(trend) = trend(&points) else {
            continue;
        };
        let Some((hours, low, high)) = crossing(&trend, limit) else {
            continue;
        };
        progress.criteria.push(Life {
            criterion: name.to_string(),
            hours,
            cycles: hours / cycle,
            epoch: None,
            extrapolated: true,
            trend_epochs: Some(trend.points),
            hours_low: Some(low),
            hours_high: high,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points on `v = 2 + 3 h` give the line exactly and no spread; a step-wise series (the
    /// deepest vertex standing still for an epoch at a time) gives its mean slope where the
    /// last difference would be zero; the crossing of `v = 14` is at `h = 4`. 1e-12.
    #[test]
    fn a_trend_sees_through_steps() {
        let line: Vec<(f64, f64)> = (0..6)
            .map(|k| (k as f64 * 0.5, 2.0 + 3.0 * k as f64 * 0.5))
            .collect();
        let t = trend(&line).unwrap();
        assert!((t.per_hour - 3.0).abs() < 1e-12 && t.per_hour_sd.abs() < 1e-12);
        let (h, lo, hi) = crossing(&t, 14.0).unwrap();
        assert!((h - 4.0).abs() < 1e-12 && (lo - 4.0).abs() < 1e-12);
        assert!((hi.unwrap() - 4.0).abs() < 1e-12);
        // 0, 0, 1, 1, 2, 2 at h = 0..5: the last difference is 0, the least-squares slope
        // sum (h - 2.5)(v - 1) / sum (h - 2.5)^2 = 8 / 17.5.
        let steps: Vec<(f64, f64)> = (0..6).map(|k| (k as f64, (k / 2) as f64)).collect();
        let t = trend(&steps).unwrap();
        assert!((t.per_hour - 8.0 / 17.5).abs() < 1e-12, "{t:?}");
        assert!(t.per_hour_sd > 0.0);
        let (h, lo, hi) = crossing(&t, 10.0).unwrap();
        assert!(lo < h && hi.is_some_and(|x| x > h));
    }

    /// The later half of the epochs, at least 3.
    #[test]
    fn recent_epochs() {
        assert_eq!(recent(2), 0..2);
        assert_eq!(recent(5), 2..5);
        assert_eq!(recent(80), 40..80);
    }

    /// A falling or flat trend never reaches a limit above it.
    #[test]
    fn no_crossing_without_a_rise() {
        let t = trend(&[(0.0, 5.0), (1.0, 5.0), (2.0, 5.0)]).unwrap();
        assert!(crossing(&t, 6.0).is_none());
    }
}
