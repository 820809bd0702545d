//! FIRE, the fast inertial relaxation engine (Bitzek, Koskinen, Gähler, Moseler & Gumbsch,
//! PRL 97, 170201, 2006) in its FIRE 2.0 form (Guénolé et al. 2020, LAMMPS' `min_style fire`
//! default; ASE's `FIRE` is the 2006 form):
//! MD with a velocity bent towards the force while the power F.v is positive, a time step that
//! grows while it stays positive, and a full stop whenever it turns negative.
//!
//! It works on flat degrees of freedom, each with a mass and a mobility (0 = fixed), so it
//! knows nothing of gels or cylinders.

/// FIRE's parameters: FIRE 2.0's (LAMMPS' defaults) with the 2006 paper's alpha_start = 0.1,
/// which needed half the steps of 0.25 on our gels.
#[derive(Debug, Clone, Copy, serde::Serialize, serde::Deserialize)]
pub struct FireParams {
    /// Initial MD time step.
    pub dt_start: f64,
    /// Largest MD time step (below the stability bound of the stiffest mode).
    pub dt_max: f64,
    /// Steps with F.v > 0 before dt may grow.
    pub n_min: u32,
    /// Factor dt grows by after `n_min` steps with F.v > 0.
    pub f_inc: f64,
    /// Factor dt shrinks by when F.v <= 0.
    pub f_dec: f64,
    /// Initial (and reset) weight of the force direction in the velocity mix.
    pub alpha_start: f64,
    /// Factor alpha shrinks by while dt grows.
    pub f_alpha: f64,
    /// No dt decrease during the first this many steps (FIRE 2.0).
    pub n_delay: u64,
    /// dt never shrinks below this.
    pub dt_min: f64,
}

impl FireParams {
    /// `dt_max` must respect the MD stability bound of the stiffest mode.
    pub fn new(dt_start: f64, dt_max: f64) -> Self {
        Self {
            dt_start,
            dt_max,
            n_min: 5,
            f_inc: 1.1,
            f_dec: 0.5,
            alpha_start: 0.1,
            f_alpha: 0.99,
            n_delay: 20,
            dt_min: 0.02 * dt_max,
        }
    }
}

/// The minimiser's state between steps.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Fire {
    /// The parameters.
    pub params: FireParams,
    /// The current MD time step.
    pub dt: f64,
    alpha: f64,
    positive_steps: u32,
    steps: u64,
    /// Velocity of each degree of freedom.
    pub vel: Vec<f64>,
}

impl Fire {
    /// A minimiser at rest for `dofs` degrees of freedom.
    pub fn new(params: FireParams, dofs: usize) -> Self {
        Self {
            params,
            dt: params.dt_start,
            alpha: params.alpha_start,
            positive_steps: 0,
            steps: 0,
            vel: vec![0.0; dofs],
        }
    }

    /// One FIRE step: mixes the velocity with the force `f` (already masked by mobility), then
    /// a semi-implicit Euler MD step of `x` with masses `m`.
    pub fn step(&mut self, x: &mut [f64], f: &[f64], m: &[f64]) {
        let p = self.params;
        self.steps += 1;
        let power: f64 = f.iter().zip(&self.vel).map(|(f, v)| f * v).sum();
        if power > 0.0 {
            let vnorm = self.vel.iter().map(|v| v * v).sum::<f64>().sqrt();
            let fnorm = f.iter().map(|f| f * f).sum::<f64>().sqrt().max(1e-300);
            let a = self.alpha;
            for (v, f) in self.vel.iter_mut().zip(f) {
                *v = (1.0 - a) * *v + a * vnorm * f / fnorm;
            }
            self.positive_steps += 1;
            if self.positive_steps > p.n_min {
                self.dt = (self.dt * p.f_inc).min(p.dt_max);
                self.alpha *= p.f_alpha;
            }
        } else {
            // FIRE 2.0 (Guénolé et al., Comput. Mater. Sci. 175, 109584, 2020): step back half
            // a step, so that the uphill motion is undone, and keep dt during the first steps.
            for (x, v) in x.iter_mut().zip(&self.vel) {
                *x -= 0.5 * self.dt * v;
            }
            self.vel.iter_mut().for_each(|v| *v = 0.0);
            if self.steps > p.n_delay {
                self.dt = (self.dt * p.f_dec).max(p.dt_min);
                self.alpha = p.alpha_start;
            }
            self.positive_steps = 0;
        }
        for ((x, v), (f, m)) in x.iter_mut().zip(self.vel.iter_mut()).zip(f.iter().zip(m)) {
            *v += self.dt * f / m;
            *x += self.dt * *v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// An anisotropic quadratic bowl U = sum k_i x_i^2 / 2 (condition number 100) is minimised
    /// to a gradient below 1e-10 in far fewer steps than its damped-dynamics decay time.
    #[test]
    fn minimises_an_ill_conditioned_quadratic() {
        let k = [1.0, 10.0, 100.0];
        let mut x = vec![1.0, -2.0, 0.5];
        let m = vec![1.0; 3];
        // Stability of the MD step for the stiffest spring: dt < 2 / sqrt(100) = 0.2.
        let mut fire = Fire::new(FireParams::new(0.01, 0.1), 3);
        let mut steps = 0;
        loop {
            let f: Vec<f64> = x.iter().zip(&k).map(|(x, k)| -k * x).collect();
            if f.iter().map(|f: &f64| f.abs()).fold(0.0, f64::max) < 1e-10 {
                break;
            }
            fire.step(&mut x, &f, &m);
            steps += 1;
            assert!(steps < 2000, "FIRE did not converge: x = {x:?}");
        }
        assert!(x.iter().all(|x| x.abs() < 1e-10));
    }
}
