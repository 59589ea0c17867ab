//! The characteristic values of a polar: least-squares fits of the computed points.
//!
//! - lift curve: α₀ where C_L(α) = 0, by linear interpolation between the two consecutive
//!   points that bracket it (or the two nearest to it, extrapolated), and C_Lα the slope of
//!   that segment — the lift-curve slope at zero lift (a straight line through every point
//!   would bias α₀ by the curvature of C_L(α) over an unsymmetric range);
//! - parabolic drag polar C_D = C_D0 + k C_L² (Oswald form; D. P. Raymer, *Aircraft Design*,
//!   6th ed., 2018, §12.6): C_D0 and e = 1/(π A k), A = b_ref²/S_ref; the same fit of C_Di
//!   gives the induced span efficiency e_i (C_Di = C_L²/(π A e_i), the planform's efficiency
//!   of lifting-line theory; 1 for the elliptic loading);
//! - pitching moment C_M = C_M0 + (dC_M/dC_L) C_L about the reference point x_ref: the
//!   aerodynamic centre, where C_M does not change with C_L, lies at
//!   x_ac = x_ref − c_ref dC_M/dC_L (x downstream; a lift L at x_ac gives the nose-up moment
//!   M_y = −(x_ac − x_ref) L about x_ref).

/// A straight line y = a + b x fitted to points by least squares.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Line {
    /// Intercept a.
    pub intercept: f64,
    /// Slope b.
    pub slope: f64,
}

/// The least-squares line through `(x, y)`; `None` for fewer than two distinct x.
pub fn fit_line(x: &[f64], y: &[f64]) -> Option<Line> {
    let n = x.len().min(y.len());
    if n < 2 {
        return None;
    }
    let mx = x[..n].iter().sum::<f64>() / n as f64;
    let my = y[..n].iter().sum::<f64>() / n as f64;
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for k in 0..n {
        sxx += (x[k] - mx) * (x[k] - mx);
        sxy += (x[k] - mx) * (y[k] - my);
    }
    if !(sxx > 0.0) {
        return None;
    }
    let slope = sxy / sxx;
    Some(Line {
        intercept: my - slope * mx,
        slope,
    })
}

/// The lift-curve slope at zero lift and the zero-lift angle [rad] of points `(alpha, cl)`
/// ordered by α: the segment of consecutive points that brackets C_L = 0 (the first one), else
/// the segment of the two points with the smallest |C_L|, and its zero.
pub fn zero_lift(alpha: &[f64], cl: &[f64]) -> Option<(f64, f64)> {
    let n = alpha.len().min(cl.len());
    if n < 2 {
        return None;
    }
    let bracket = (0..n - 1).find(|&k| cl[k] * cl[k + 1] <= 0.0 && cl[k] != cl[k + 1]);
    let k = match bracket {
        Some(k) => k,
        None => {
            let nearest = (0..n)
                .min_by(|&a, &b| cl[a].abs().total_cmp(&cl[b].abs()))
                .unwrap_or(0);
            nearest.min(n - 2)
        }
    };
    let slope = (cl[k + 1] - cl[k]) / (alpha[k + 1] - alpha[k]);
    if !(slope.is_finite() && slope != 0.0) {
        return None;
    }
    Some((slope, alpha[k] - cl[k] / slope))
}

/// The characteristic values of one polar (flexible or rigid).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PolarFit {
    /// Lift-curve slope C_Lα [1/rad].
    #[serde(rename = "CL_alpha_per_rad")]
    pub cl_alpha: f64,
    /// Zero-lift angle of attack α₀ [deg].
    pub alpha_zero_lift_deg: f64,
    /// Zero-lift drag coefficient C_D0 of the parabolic polar [-].
    #[serde(rename = "CD0")]
    pub cd0: f64,
    /// Oswald span efficiency e of the parabolic polar C_D = C_D0 + C_L²/(π A e) [-].
    pub oswald_efficiency: f64,
    /// Induced span efficiency e_i of C_Di = C_L²/(π A e_i) (through the origin) [-].
    pub span_efficiency: f64,
    /// C_M at C_L = 0 about the reference point [-].
    #[serde(rename = "CM0")]
    pub cm0: f64,
    /// dC_M/dC_L about the reference point [-] (negative: statically stable in pitch about it).
    #[serde(rename = "dCM_dCL")]
    pub dcm_dcl: f64,
    /// Aerodynamic centre x_ac [m], global frame (x downstream).
    pub aerodynamic_centre_x_m: f64,
}

/// The columns of a polar's points, ordered by α.
#[derive(Debug, Clone, Copy)]
pub struct PolarColumns<'a> {
    /// Angles of attack [rad].
    pub alpha: &'a [f64],
    /// Lift coefficients.
    pub cl: &'a [f64],
    /// Drag coefficients.
    pub cd: &'a [f64],
    /// Induced drag coefficients.
    pub cdi: &'a [f64],
    /// Pitching-moment coefficients about the reference point.
    pub cm: &'a [f64],
}

/// Fits the polar of `points` for the aspect ratio `aspect_ratio` = b_ref²/S_ref, the
/// reference chord `chord` [m] and the moment reference x `x_ref` [m]; `None` when the points
/// do not define the fits (fewer than two distinct α or C_L).
pub fn fit_polar(
    points: &PolarColumns<'_>,
    aspect_ratio: f64,
    chord: f64,
    x_ref: f64,
) -> Option<PolarFit> {
    let PolarColumns {
        alpha,
        cl,
        cd,
        cdi,
        cm,
    } = *points;
    let (cl_alpha, alpha_zero) = zero_lift(alpha, cl)?;
    let cl2: Vec<f64> = cl.iter().map(|c| c * c).collect();
    let drag = fit_line(&cl2, cd)?;
    // C_Di = k_i C_L² through the origin: k_i = Σ C_Di C_L² / Σ C_L⁴.
    let (num, den) = cl2
        .iter()
        .zip(cdi)
        .fold((0.0, 0.0), |(n, d), (c2, di)| (n + c2 * di, d + c2 * c2));
    let ki = num / den;
    let moment = fit_line(cl, cm)?;
    let pi_a = std::f64::consts::PI * aspect_ratio;
    Some(PolarFit {
        cl_alpha,
        alpha_zero_lift_deg: alpha_zero.to_degrees(),
        cd0: drag.intercept,
        oswald_efficiency: 1.0 / (pi_a * drag.slope),
        span_efficiency: 1.0 / (pi_a * ki),
        cm0: moment.intercept,
        dcm_dcl: moment.slope,
        aerodynamic_centre_x_m: x_ref - chord * moment.slope,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Points of an exact polar give back its parameters to round-off.
    #[test]
    fn fits_recover_an_exact_polar() {
        let (cla, a0, cd0, k, cm0, dcm) = (5.2, -0.035, 0.008, 0.045, -0.07, -0.12);
        let alpha: Vec<f64> = (-3..=8).map(|d| f64::from(d).to_radians()).collect();
        let cl: Vec<f64> = alpha.iter().map(|a| cla * (a - a0)).collect();
        let cd: Vec<f64> = cl.iter().map(|c| cd0 + k * c * c).collect();
        let cdi: Vec<f64> = cl.iter().map(|c| 0.9 * k * c * c).collect();
        let cm: Vec<f64> = cl.iter().map(|c| cm0 + dcm * c).collect();
        let ar = 8.0;
        let columns = PolarColumns {
            alpha: &alpha,
            cl: &cl,
            cd: &cd,
            cdi: &cdi,
            cm: &cm,
        };
        let f = fit_polar(&columns, ar, 0.7, 0.1).unwrap();
        let pi_a = std::f64::consts::PI * ar;
        assert!((f.cl_alpha - cla).abs() < 1e-12);
        assert!((f.alpha_zero_lift_deg - a0.to_degrees()).abs() < 1e-10);
        assert!((f.cd0 - cd0).abs() < 1e-14);
        assert!((f.oswald_efficiency - 1.0 / (pi_a * k)).abs() < 1e-12);
        assert!((f.span_efficiency - 1.0 / (pi_a * 0.9 * k)).abs() < 1e-12);
        assert!((f.cm0 - cm0).abs() < 1e-14 && (f.dcm_dcl - dcm).abs() < 1e-13);
        assert!((f.aerodynamic_centre_x_m - (0.1 + 0.7 * 0.12)).abs() < 1e-13);
        assert!(fit_line(&[1.0], &[2.0]).is_none());
        // α₀ on the bracketing segment of a curved lift curve: exact where C_L crosses zero
        // between two points of a symmetric function, whatever the range.
        let alpha = [-0.02, 0.0, 0.04, 0.08];
        let cl: Vec<f64> = alpha.iter().map(|a: &f64| 5.0 * a.sin()).collect();
        let (slope, a0) = zero_lift(&alpha, &cl).unwrap();
        assert_eq!(a0, 0.0);
        assert!((slope - 5.0 * 0.02f64.sin() / 0.02).abs() < 1e-12);
        // No bracket: the two points nearest to zero lift, extrapolated.
        let (slope, a0) = zero_lift(&[0.1, 0.2, 0.3], &[1.0, 2.0, 3.0]).unwrap();
        assert!((slope - 10.0).abs() < 1e-12 && a0.abs() < 1e-15);
        assert!(fit_line(&[1.0, 1.0], &[2.0, 3.0]).is_none());
    }
}
