//! A scalar with its gradient over the design variables, so that composite functions (C_L,
//! sink speed, range …) of the adjoint's base functions carry exact derivatives by the chain
//! rule: forward mode over a handful of elementary operations.

use std::ops::{Add, Div, Mul, Neg, Sub};

/// f and ∂f/∂x (physical design variables).
#[derive(Debug, Clone, PartialEq)]
pub struct Quantity {
    /// The value.
    pub value: f64,
    /// ∂value/∂x_j.
    pub gradient: Vec<f64>,
}

impl Quantity {
    /// A constant (zero gradient) over `n` variables.
    pub fn constant(value: f64, n: usize) -> Self {
        Self {
            value,
            gradient: vec![0.0; n],
        }
    }

    /// f^p: ∂ = p f^(p−1) ∂f.
    pub fn powf(&self, p: f64) -> Self {
        let d = p * self.value.powf(p - 1.0);
        self.map(self.value.powf(p), d)
    }

    /// √f.
    pub fn sqrt(&self) -> Self {
        let s = self.value.sqrt();
        self.map(s, 0.5 / s)
    }

    /// s f for a constant s.
    pub fn scale(&self, s: f64) -> Self {
        self.map(s * self.value, s)
    }

    fn map(&self, value: f64, derivative: f64) -> Self {
        Self {
            value,
            gradient: self.gradient.iter().map(|g| derivative * g).collect(),
        }
    }
}

impl Add for &Quantity {
    type Output = Quantity;
    fn add(self, o: &Quantity) -> Quantity {
        Quantity {
            value: self.value + o.value,
            gradient: self
                .gradient
                .iter()
                .zip(&o.gradient)
                .map(|(a, b)| a + b)
                .collect(),
        }
    }
}

impl Sub for &Quantity {
    type Output = Quantity;
    fn sub(self, o: &Quantity) -> Quantity {
        Quantity {
            value: self.value - o.value,
            gradient: self
                .gradient
                .iter()
                .zip(&o.gradient)
                .map(|(a, b)| a - b)
                .collect(),
        }
    }
}

// The product and quotient rules mix operators by nature.
#[allow(clippy::suspicious_arithmetic_impl)]
impl Mul for &Quantity {
    type Output = Quantity;
    fn mul(self, o: &Quantity) -> Quantity {
        Quantity {
            value: self.value * o.value,
            gradient: self
                .gradient
                .iter()
                .zip(&o.gradient)
                .map(|(a, b)| a * o.value + self.value * b)
                .collect(),
        }
    }
}

#[allow(clippy::suspicious_arithmetic_impl)]
impl Div for &Quantity {
    type Output = Quantity;
    fn div(self, o: &Quantity) -> Quantity {
        let q = self.value / o.value;
        Quantity {
            value: q,
            gradient: self
                .gradient
                .iter()
                .zip(&o.gradient)
                .map(|(a, b)| (a - q * b) / o.value)
                .collect(),
        }
    }
}

impl Neg for &Quantity {
    type Output = Quantity;
    fn neg(self) -> Quantity {
        self.scale(-1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// f(x, y) = √(x y) / (x − y)^1.5 + 3x: every operation against central differences.
    #[test]
    fn chain_rule_matches_central_differences() {
        let f = |x: f64, y: f64| {
            let (qx, qy) = (
                Quantity {
                    value: x,
                    gradient: vec![1.0, 0.0],
                },
                Quantity {
                    value: y,
                    gradient: vec![0.0, 1.0],
                },
            );
            let a = (&qx * &qy).sqrt();
            let b = (&qx - &qy).powf(1.5);
            &(&a / &b) + &qx.scale(3.0)
        };
        let (x, y) = (2.3, 0.7);
        let q = f(x, y);
        let h = 1e-6;
        let dx = (f(x + h, y).value - f(x - h, y).value) / (2.0 * h);
        let dy = (f(x, y + h).value - f(x, y - h).value) / (2.0 * h);
        assert!((q.gradient[0] - dx).abs() < 1e-8 * dx.abs());
        assert!((q.gradient[1] - dy).abs() < 1e-8 * dy.abs());
        assert_eq!((-&q).value, -q.value);
    }
}
