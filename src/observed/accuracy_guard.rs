//! The fast path's accuracy guard: a fast-loop summary against the fully resolved one of the
//! same scenario, quantity by quantity, each against its tolerance (issue 15's): per-ball mean
//! loads, contact angles, orbital and spin speeds and slip speeds within 1 %; ball/race power
//! and the wear rates of the races and of the ball set within 2 %; the cage's speed within 0.5 %, its whirl ratio
//! within 2 % and its mean land force within 5 %. The pocket forces and pocket wear rates are
//! the statistics of the cage's chaotic impacts: they are reported, and judged against the
//! run-to-run spread of replicates by the benchmark, not here; so are the largest pocket force
//! and the land force's scatter, which the fast path reads higher (its steps resolve the
//! hardest impacts' peaks less well).

use super::dynamics_summary::DynamicsSummary;

/// One guarded quantity: the largest relative difference over its members.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Check {
    pub quantity: &'static str,
    /// The member with the largest difference (`ball 3 inner_load_mean_n`).
    pub worst: String,
    /// `|fast - resolved| / |resolved|` of that member.
    pub relative_difference: f64,
    /// `None`: reported only.
    pub tolerance: Option<f64>,
}

impl Check {
    pub fn passes(&self) -> bool {
        self.tolerance.is_none_or(|t| self.relative_difference <= t)
    }
}

/// Every check of `fast` against `resolved` (same scenario, same length).
pub fn compare(fast: &DynamicsSummary, resolved: &DynamicsSummary) -> Vec<Check> {
    let mut checks = Vec::new();
    let mut add = |quantity, tolerance, pairs: Vec<(String, f64, f64)>| {
        let mut worst = (0.0, String::new());
        for (name, a, b) in pairs {
            // A member that is zero in the resolved run (an unloaded contact) has no relative
            // difference.
            if b.abs() > 1e-300 && (a - b).abs() / b.abs() >= worst.0 {
                worst = ((a - b).abs() / b.abs(), name);
            }
        }
        checks.push(Check {
            quantity,
            worst: worst.1,
            relative_difference: worst.0,
            tolerance,
        });
    };
    let per_ball = |pick: &dyn Fn(&serde_json::Value) -> Vec<(String, f64)>| {
        let (a, b) = (
            serde_json::to_value(&fast.balls).unwrap_or_default(),
            serde_json::to_value(&resolved.balls).unwrap_or_default(),
        );
        let (a, b) = (pick(&a), pick(&b));
        a.into_iter()
            .zip(b)
            .map(|((name, x), (_, y))| (name, x, y))
            .collect::<Vec<_>>()
    };
    let keys = |wanted: &'static [&'static str]| {
        move |v: &serde_json::Value| {
            let mut out = Vec::new();
            for (j, ball) in v.as_array().into_iter().flatten().enumerate() {
                for key in wanted {
                    if let Some(x) = ball[*key].as_f64() {
                        out.push((format!("ball {j} {key}"), x));
                    }
                }
            }
            out
        }
    };
    add(
        "per-ball mean loads, angles, speeds, slips",
        Some(0.01),
        per_ball(&keys(&[
            "inner_load_mean_n",
            "outer_load_mean_n",
            "inner_contact_angle_mean_deg",
            "outer_contact_angle_mean_deg",
            "orbital_speed_mean_rad_s",
            "spin_speed_mean_rad_s",
            "inner_slip_speed_mean_m_s",
            "outer_slip_speed_mean_m_s",
        ])),
    );
    add(
        "ball/race power",
        Some(0.02),
        vec![(
            "power_loss_w.ball_race".into(),
            fast.power_loss_w.ball_race,
            resolved.power_loss_w.ball_race,
        )],
    );
    let (wf, wr) = (&fast.wear_rates_m3_s, &resolved.wear_rates_m3_s);
    // The balls' wear as a set: each ball's own rate includes its wear at its pocket, which
    // carries the impacts' scatter (reported below).
    add(
        "ball set and race wear rates",
        Some(0.02),
        vec![
            ("inner race".to_string(), wf.inner_race, wr.inner_race),
            ("outer race".to_string(), wf.outer_race, wr.outer_race),
            (
                "all balls".to_string(),
                wf.balls.iter().sum(),
                wr.balls.iter().sum(),
            ),
        ],
    );
    add(
        "each ball's wear rate (races and pocket)",
        None,
        wf.balls
            .iter()
            .zip(&wr.balls)
            .enumerate()
            .map(|(j, (a, b))| (format!("ball {j}"), *a, *b))
            .collect(),
    );
    let (cf, cr) = (&fast.cage.motion, &resolved.cage.motion);
    add(
        "cage speed",
        Some(0.005),
        vec![(
            "speed_mean_rad_s".into(),
            cf.speed_mean_rad_s,
            cr.speed_mean_rad_s,
        )],
    );
    add(
        "cage whirl ratio",
        Some(0.02),
        vec![("whirl_ratio".into(), cf.whirl_ratio, cr.whirl_ratio)],
    );
    add(
        "cage land force mean",
        Some(0.05),
        vec![(
            "land_force_mean_n".into(),
            cf.land_force_mean_n,
            cr.land_force_mean_n,
        )],
    );
    add(
        "cage land wear rate",
        None,
        vec![("cage_land".into(), wf.cage_land, wr.cage_land)],
    );
    add(
        "pocket wear rates (all pockets)",
        None,
        vec![(
            "sum of cage_pockets".into(),
            wf.cage_pockets.iter().sum(),
            wr.cage_pockets.iter().sum(),
        )],
    );
    add(
        "per-ball pocket load means",
        None,
        per_ball(&keys(&["pocket_load_mean_n"])),
    );
    // The hardest impacts' peaks, which the fast path's 14 us steps resolve less well than the
    // resolved path's 2.4 us ones while their means agree: over eight replicates of 200
    // revolutions the largest pocket force read 43 to 50 N on the fast path (sd 35 to 62 %)
    // against 29 N (sd 17 to 22 %), the land force's scatter 8.1 to 8.5 N against 6.0 (README,
    // "Speed of the fast loop"). Reported, so that a user reading them knows.
    add(
        "pocket force peak (the hardest impact)",
        None,
        vec![(
            "pocket_force_peak_n".into(),
            cf.pocket_force_peak_n,
            cr.pocket_force_peak_n,
        )],
    );
    add(
        "cage land force standard deviation",
        None,
        vec![(
            "land_force_std_n".into(),
            cf.land_force_std_n,
            cr.land_force_std_n,
        )],
    );
    checks
}

/// The checks as a table, one line each, failures marked.
pub fn report(checks: &[Check]) -> String {
    checks
        .iter()
        .map(|c| {
            let verdict = match c.tolerance {
                Some(t) if c.passes() => format!("ok (tolerance {:.1} %)", 100.0 * t),
                Some(t) => format!("FAILS (tolerance {:.1} %)", 100.0 * t),
                None => "reported".to_string(),
            };
            format!(
                "  {:44} {:8.3} %  {:24} {}\n",
                c.quantity,
                100.0 * c.relative_difference,
                verdict,
                c.worst
            )
        })
        .collect()
}
