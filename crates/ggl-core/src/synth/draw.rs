use rand::RngExt;
use serde_json::{Map, Value};

use crate::math::Real;
use crate::rng::{GglRng, seeded};

/// Draws a shape's parameters from a seeded stream and records each one by name, so that
/// `index.json` lists exactly what was drawn.
pub struct Draw {
    rng: GglRng,
    params: Map<String, Value>,
}

impl Draw {
    /// A fresh stream.
    pub fn new(seed: u64) -> Self {
        Draw {
            rng: seeded(seed),
            params: Map::new(),
        }
    }

    fn record(&mut self, name: &str, v: Value) {
        self.params.insert(name.to_string(), v);
    }

    /// A real number uniform in `[lo, hi)`.
    pub fn uniform(&mut self, name: &str, lo: Real, hi: Real) -> Real {
        let u: f64 = self.rng.random();
        let v = (lo as f64 + (hi - lo) as f64 * u) as Real;
        // Through the shortest decimal form, so the JSON shows 0.45 rather than 0.449999988.
        let shown: f64 = v.to_string().parse().unwrap_or(v as f64);
        self.record(name, Value::from(shown));
        v
    }

    /// An integer uniform in `lo..=hi`.
    pub fn int(&mut self, name: &str, lo: usize, hi: usize) -> usize {
        let v = self.rng.random_range(lo..=hi);
        self.record(name, Value::from(v));
        v
    }

    /// True with probability `p`.
    pub fn flag(&mut self, name: &str, p: f64) -> bool {
        let v = self.rng.random::<f64>() < p;
        self.record(name, Value::from(v));
        v
    }

    /// One of `options`, with the given weights.
    pub fn choice<'a>(&mut self, name: &str, options: &[(&'a str, f64)]) -> &'a str {
        let total: f64 = options.iter().map(|o| o.1).sum();
        let mut u = self.rng.random::<f64>() * total;
        let mut pick = options[options.len() - 1].0;
        for (o, w) in options {
            if u < *w {
                pick = o;
                break;
            }
            u -= w;
        }
        self.record(name, Value::from(pick));
        pick
    }

    /// Everything drawn so far.
    pub fn into_params(self) -> Value {
        Value::Object(self.params)
    }
}
