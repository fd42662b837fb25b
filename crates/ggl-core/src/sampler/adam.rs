use crate::math::Real;

/// Adam on a flat vector, its state kept across steps (GG-Langevin's guidance optimiser).
#[derive(Clone, Debug)]
pub struct Adam {
    m: Vec<Real>,
    v: Vec<Real>,
    t: i32,
    /// First-moment decay. Default 0.9.
    pub beta1: Real,
    /// Second-moment decay. Default 0.999.
    pub beta2: Real,
    /// Added to the root of the second moment. Default 1e-8.
    pub eps: Real,
}

impl Adam {
    /// Fresh state for vectors of length `n`.
    pub fn new(n: usize) -> Self {
        Adam {
            m: vec![0.0; n],
            v: vec![0.0; n],
            t: 0,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-8,
        }
    }

    /// Move `z` by one Adam step of learning rate `lr` along the gradient `g`.
    pub fn step(&mut self, z: &mut [Real], g: &[Real], lr: Real) {
        self.t += 1;
        let (b1, b2) = (self.beta1, self.beta2);
        let c1 = 1.0 - b1.powi(self.t);
        let c2 = 1.0 - b2.powi(self.t);
        for i in 0..z.len() {
            self.m[i] = b1 * self.m[i] + (1.0 - b1) * g[i];
            self.v[i] = b2 * self.v[i] + (1.0 - b2) * g[i] * g[i];
            let mh = self.m[i] / c1;
            let vh = self.v[i] / c2;
            z[i] -= lr * mh / (vh.sqrt() + self.eps);
        }
    }
}
