//! Reference loadings of lifting-line theory, against which computed spanwise loads are
//! judged.

/// Elliptic spanwise loading of a given total lift over a strip line of length B (the sum of
/// the strip widths in the y–z plane): l'(ξ) = l₀ √(1 − ξ²), with ξ = t/B from the root of a
/// half-span model (t the arc length along the quarter-chord line) or ξ = (2t − B)/B across a
/// full span. Both integrate to L = π l₀ B / 4, so l₀ = 4L/(πB) (J. D. Anderson,
/// *Fundamentals of Aerodynamics*, 6th ed., 2017, §5.3.1, eq. 5.36 for
/// Γ(y) = Γ₀√(1 − (2y/b)²) and L = ρV∞Γ₀bπ/4). Of all loadings of a planar wing it has the
/// least induced drag for its lift (Anderson §5.3.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EllipticLoading {
    /// Peak lift per span l₀ \[N/m\].
    pub peak: f64,
    /// Length of the strip line B \[m\].
    pub length: f64,
    /// True for a half-span model (peak at t = 0).
    pub symmetric: bool,
}

impl EllipticLoading {
    /// The elliptic loading of total lift `lift` \[N\] over a line of length `length` \[m\].
    pub fn with_lift(lift: f64, length: f64, symmetric: bool) -> Self {
        Self {
            peak: 4.0 * lift / (std::f64::consts::PI * length),
            length,
            symmetric,
        }
    }

    /// l'(t) \[N/m\] at arc length t ∈ \[0, B\] from the first strip edge.
    pub fn lift_per_span(&self, t: f64) -> f64 {
        let xi = if self.symmetric {
            t / self.length
        } else {
            (2.0 * t - self.length) / self.length
        };
        self.peak * (1.0 - xi * xi).max(0.0).sqrt()
    }

    /// Total lift of the distribution, π l₀ B / 4 \[N\].
    pub fn total_lift(&self) -> f64 {
        std::f64::consts::PI * self.peak * self.length / 4.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The loading integrates to the lift it was made for (midpoint rule on 20 000 strips,
    /// 1e-6: the square-root end singularity of the slope limits the rule's order), half and
    /// full span alike, peaks at the root (half) or the centre (full) and vanishes at the tips.
    #[test]
    fn elliptic_loading_integrates_to_its_lift() {
        for symmetric in [true, false] {
            let e = EllipticLoading::with_lift(1500.0, 7.5, symmetric);
            let n = 20_000;
            let h = e.length / n as f64;
            let lift: f64 = (0..n)
                .map(|k| e.lift_per_span((k as f64 + 0.5) * h) * h)
                .sum();
            assert!((lift / 1500.0 - 1.0).abs() < 1e-6, "{lift}");
            assert!((e.total_lift() - 1500.0).abs() < 1e-9);
            let peak_at = if symmetric { 0.0 } else { 0.5 * e.length };
            assert!((e.lift_per_span(peak_at) - e.peak).abs() < 1e-12);
            assert_eq!(e.lift_per_span(e.length), 0.0);
        }
    }
}
