//! Result files of the tailoring study (`results/<case>/`): `speed_sweep.csv`,
//! `speed_sweep.md`, `summary.md`, `tailoring.json` and the optimisation's `history.sqlite`.

use std::fmt::Write as _;

use crate::study::TailoringResult;

/// Every sweep point as CSV.
pub const SPEED_SWEEP_CSV: &str = "speed_sweep.csv";
/// The sweeps as Markdown tables.
pub const SPEED_SWEEP_MD: &str = "speed_sweep.md";
/// The study summary as Markdown.
pub const SUMMARY_MD: &str = "summary.md";
/// The whole result as JSON.
pub const TAILORING_JSON: &str = "tailoring.json";

/// Every sweep point as CSV: one row per (ply count, wing, speed).
pub fn speed_sweep_csv(result: &TailoringResult) -> String {
    let mut out = String::from(
        "n_plies,wing,V1,V2,V3,V4,speed_m_s,CL,CDi,CDv,downforce_N,drag_N,tip_deflection_m,\
         tip_twist_deg,failure_index,converged\n",
    );
    for p in &result.plies {
        for s in &p.sweeps {
            let v = s.lamination_parameters;
            for q in &s.points {
                let _ = writeln!(
                    out,
                    "{},{},{:.6},{:.6},{:.6},{:.6},{:.3},{:.8e},{:.8e},{:.8e},{:.8e},{:.8e},\
                     {:.8e},{:.8e},{:.8e},{}",
                    p.n_plies,
                    s.wing,
                    v[0],
                    v[1],
                    v[2],
                    v[3],
                    q.speed_m_s,
                    q.cl,
                    q.cdi,
                    q.cdv,
                    q.downforce_n,
                    q.drag_n,
                    q.tip_deflection_m,
                    q.tip_twist_deg,
                    q.failure_index,
                    q.converged
                );
            }
        }
    }
    out
}

/// The sweeps as Markdown tables, one per ply count and wing.
pub fn speed_sweep_markdown(result: &TailoringResult) -> String {
    let mut out = format!("# {} — speed sweeps\n", result.case);
    for p in &result.plies {
        for s in &p.sweeps {
            let v = s.lamination_parameters;
            let _ = writeln!(
                out,
                "\n## {} plies, {} wing (V = [{:.4}, {:.4}, {:.4}, {:.4}])\n",
                p.n_plies, s.wing, v[0], v[1], v[2], v[3]
            );
            out.push_str(
                "| V [m/s] | CL | CDi | CDv | downforce [N] | tip deflection [mm] | tip twist [deg] \
                 | first-ply failure index |\n|---:|---:|---:|---:|---:|---:|---:|---:|\n",
            );
            for q in &s.points {
                let _ = writeln!(
                    out,
                    "| {:.0} | {:.4} | {:.5} | {:.5} | {:.1} | {:.2} | {:.3} | {:.3} |",
                    q.speed_m_s,
                    q.cl,
                    q.cdi,
                    q.cdv,
                    q.downforce_n,
                    q.tip_deflection_m * 1e3,
                    q.tip_twist_deg,
                    q.failure_index
                );
            }
        }
    }
    out
}

/// The study summary as Markdown: the ply-count table, the optima, the stacking sequences and
/// the car performance.
pub fn summary_markdown(result: &TailoringResult) -> String {
    let s = &result.settings;
    let mut out = format!(
        "# {} — aeroelastic tailoring study\n\nMinimise CDi at {} m/s over the skin's V1–V4 with \
         the downforce at {} m/s within ±{:.1} % of the benchmark's (two-sided band); \
         {} aeroelastic evaluations in all; {:.1} s.\n\n",
        result.case,
        s.design_speed_m_s,
        s.cornering_speed_m_s,
        100.0 * s.downforce_band,
        result.evaluations,
        result.wall_time_s
    );
    let _ = writeln!(
        out,
        "| plies | wing | V1 | V2 | V3 | V4 | CDi at {rs} m/s | CDi reduction | downforce at {cs} \
         m/s [N] | downforce change | in band | max first-ply failure index | sweep converged \
         |\n|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---|---:|---|",
        rs = s.report_speed_m_s,
        cs = s.cornering_speed_m_s
    );
    for p in &result.plies {
        for (c, w) in p.comparison.iter().zip(&p.sweeps) {
            let v = w.lamination_parameters;
            let _ = writeln!(
                out,
                "| {} | {} | {:.3} | {:.3} | {:.3} | {:.3} | {:.5} | {:.2} % | {:.2} | {:+.2} % | {} \
                 | {:.3} | {} |",
                p.n_plies,
                c.wing,
                v[0],
                v[1],
                v[2],
                v[3],
                c.cdi_report,
                100.0 * c.cdi_reduction,
                c.cornering_downforce_n,
                100.0 * c.downforce_change,
                if c.within_band { "yes" } else { "no" },
                c.max_failure_index,
                if c.sweep_converged { "yes" } else { "no" }
            );
        }
    }
    out.push_str("\n## Optima and recovered stacking sequences\n\n");
    out.push_str(
        "| plies | optimum V | status | evaluations | screened | closest stacking [deg] | misfit \
         | selected stacking [deg] (best of N closest, then k local moves; M laminates analysed) | misfit \
         |\n|---:|---|---|---:|---:|---|---:|---|---:|\n",
    );
    let fmt_v = |v: &[f64; 4]| format!("[{:.3}, {:.3}, {:.3}, {:.3}]", v[0], v[1], v[2], v[3]);
    let fmt_a = |a: &[f64]| {
        a.iter()
            .map(|x| format!("{x:.0}"))
            .collect::<Vec<_>>()
            .join("/")
    };
    for p in &result.plies {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | [{}] | {:.2e} | [{}] ({}; k = {}, M = {}) | {:.2e} |",
            p.n_plies,
            fmt_v(&p.optimum.lamination_parameters),
            p.optimum.status,
            p.optimum.evaluations,
            p.optimum.screened,
            fmt_a(&p.stacking.angles_deg),
            p.stacking.misfit,
            fmt_a(&p.selected_stacking.angles_deg),
            p.selected_stacking.leaves_visited,
            p.refinement.steps,
            p.refinement.evaluations,
            p.selected_stacking.misfit
        );
    }
    let _ = writeln!(
        out,
        "\n## Car performance\n\nCar: {} kg, frontal area {} m², body C_D {} and C_L {} on it, μ {}, \
         μ_r {}, traction {} N, power {} kW; turn radius R = {:.2} m ({} g at {} m/s); {} s \
         from rest (RK4, Δt = {} s). The wing's coefficients are interpolated linearly in speed \
         from its sweep.\n",
        s.car.mass_kg,
        s.car.frontal_area_m2,
        s.car.body_drag_coefficient,
        s.car.body_downforce_coefficient,
        s.car.tyre_friction,
        s.car.rolling_coefficient,
        s.car.traction_force_n,
        s.car.power_w / 1e3,
        result.turn_radius_m,
        s.car.lateral_acceleration_g,
        s.cornering_speed_m_s,
        s.car.acceleration_time_s,
        s.car.time_step_s
    );
    out.push_str(
        "| plies | wing | cornering speed [m/s] | speed after [m/s] | distance after [m] |\n\
         |---:|---|---:|---:|---:|\n",
    );
    for p in &result.plies {
        for c in &p.car {
            let _ = writeln!(
                out,
                "| {} | {} | {:.4} | {:.4} | {:.3} |",
                p.n_plies, c.wing, c.cornering_speed_m_s, c.speed_after_m_s, c.distance_after_m
            );
        }
    }
    out
}

/// The whole result as JSON (non-finite numbers become null).
pub fn tailoring_json(result: &TailoringResult) -> String {
    serde_json::to_value(result)
        .and_then(|v| serde_json::to_string_pretty(&v))
        .unwrap_or_default()
}
