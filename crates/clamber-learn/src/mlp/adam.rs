//! Adam, the optimiser of [`Mlp::fit`](super::Mlp::fit).

use super::layer::Layer;

pub(super) struct Adam {
    pub(super) m: Vec<(Vec<f64>, Vec<f64>)>,
    pub(super) v: Vec<(Vec<f64>, Vec<f64>)>,
    pub(super) t: i32,
}

impl Adam {
    pub(super) fn new(layers: &[Layer]) -> Adam {
        let zeros = || layers.iter().map(|l| (vec![0.0; l.w.len()], vec![0.0; l.b.len()])).collect();
        Adam { m: zeros(), v: zeros(), t: 0 }
    }

    pub(super) fn step(&mut self, layers: &mut [Layer], grads: &[Layer], scale: f64, lr: f64, wd: f64) {
        const B1: f64 = 0.9;
        const B2: f64 = 0.999;
        const EPS: f64 = 1e-8;
        self.t += 1;
        let c1 = 1.0 - B1.powi(self.t);
        let c2 = 1.0 - B2.powi(self.t);
        for (k, l) in layers.iter_mut().enumerate() {
            let upd = |p: &mut [f64], g: &[f64], m: &mut [f64], v: &mut [f64], decay: f64| {
                for i in 0..p.len() {
                    let gi = g[i] * scale + decay * p[i];
                    m[i] = B1 * m[i] + (1.0 - B1) * gi;
                    v[i] = B2 * v[i] + (1.0 - B2) * gi * gi;
                    p[i] -= lr * (m[i] / c1) / ((v[i] / c2).sqrt() + EPS);
                }
            };
            let (mw, mb) = &mut self.m[k];
            let (vw, vb) = &mut self.v[k];
            upd(&mut l.w, &grads[k].w, mw, vw, wd);
            upd(&mut l.b, &grads[k].b, mb, vb, 0.0);
        }
    }
}
