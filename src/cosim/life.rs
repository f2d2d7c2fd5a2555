//! A life criterion extrapolated from its trend over recent epochs.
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
