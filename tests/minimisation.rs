//! The energy FIRE minimises against the forces it moves along: in `Mode::Minimisation` every
//! bead's force (`bead_forces`) and every cylinder's total force must be minus the
//! finite-difference gradient of `energies().total()`, with every term on at once (bonds,
//! cohesion, gel gravity, the gel-cylinder coupling, the soft cylinder pair and the weight as a
//! dead load). The per-term tests (tests/forces.rs) check each term alone; this checks that
//! the field adds them, and reports their energies, consistently.

mod common;

use cheerios::dynamics::Cylinder;
use cheerios::force::{Body, CylinderForces, FieldParams, ForceField, Mode};
use cheerios::gel::lattice::{self, Lattice};
use cheerios::gel::Gel;
use cheerios::kernel::KernelOptions;
use cheerios::pipeline::SimulationParams;
use cheerios::util::SplitMix64;
use rapier2d_f64::math::Vector;

struct Setup {
    params: SimulationParams,
    field: FieldParams,
    lattice: Lattice,
    spacing: f64,
}

impl Setup {
    /// The total energy and the forces (beads, then cylinders) at these bead and body positions.
    fn evaluate(&self, beads: &[Vector], bodies: &[Body]) -> (f64, Vec<Vector>, Vec<Vector>) {
        let g = &self.params.gel;
        let mut l = lattice::build(g.lattice, self.spacing, g.width, g.depth, g.walls);
        l.pos = beads.to_vec();
        let mut gel = Gel::from_lattice(&l, self.params.gel.bead_mass, self.params.gel.damping);
        let mut field =
            ForceField::new(&self.field, &l, &gel, self.params.dt, KernelOptions::threads(1), None).unwrap();
        let mut out = CylinderForces::default();
        field.compute(&mut gel, bodies, &mut out, Mode::Minimisation).unwrap();
        (field.energies().total(), field.bead_forces().to_vec(), out.total)
    }
}

#[test]
fn minimisation_forces_are_minus_the_gradient_of_the_reported_energy() {
    let s = common::bundled(
        "pair.toml",
        &[
            "gel.width=16",
            "gel.depth=5",
            "gel.cohesion=true",
            "gel.gravity=0.05",
            "cylinders.radius=1.5",
            "cylinders.gap=0.1",
            "cylinders.contact=\"soft\"",
        ],
    );
    let params = s.simulation_params().unwrap();
    let field = params.gel.field(&params.contact);
    let g = &params.gel;
    let r0 = cheerios::force::bond::rest_length(g.stiffness, g.bond_length, g.bond_length).unwrap();
    let lattice = lattice::build(g.lattice, r0, g.width, g.depth, g.walls);
    let setup = Setup { params: params.clone(), field, lattice, spacing: r0 };

    // Jittered beads (a few % of a spacing, the size of the model's strains), and the two
    // cylinders resting just inside the walls' range over the surface.
    let mut rng = SplitMix64::new(7);
    let beads: Vec<Vector> = setup
        .lattice
        .pos
        .iter()
        .map(|p| *p + Vector::new(rng.next_f64() - 0.5, rng.next_f64() - 0.5) * (0.06 * r0))
        .collect();
    let top = beads.iter().map(|p| p.y).fold(f64::MIN, f64::max);
    let bodies: Vec<Body> = params
        .cylinders
        .iter()
        .map(|c| Cylinder::from(c).body(Vector::new(c.x, top + 1.02 * c.sigma)))
        .collect();
    let (_, bead_forces, body_forces) = setup.evaluate(&beads, &bodies);

    // Central differences, h = 1e-6: truncation ~ h^2 U'''/6 is < 1e-8 relative for the
    // stiffest term here (r^-12 walls at r ~ sigma), rounding ~ 1e-16 E / h with E ~ 1e3
    // gives ~1e-7 absolute. 1e-5 relative plus 1e-5 absolute separates both from any real
    // inconsistency (a term's force without its energy, a sign, a double count: all O(1)).
    let h = 1e-6;
    let close = |f: f64, fd: f64| (f - fd).abs() < 1e-5 * f.abs().max(fd.abs()) + 1e-5;
    let mut checked = 0;
    for i in 0..beads.len() {
        for axis in 0..2 {
            let mut p = beads.clone();
            p[i][axis] += h;
            let up = setup.evaluate(&p, &bodies).0;
            p[i][axis] -= 2.0 * h;
            let down = setup.evaluate(&p, &bodies).0;
            let fd = -(up - down) / (2.0 * h);
            let f = bead_forces[i][axis];
            assert!(close(f, fd), "bead {i} axis {axis}: force {f} against -dE/dx {fd}");
            checked += (f.abs() > 1e-2) as usize;
        }
    }
    for (k, force) in body_forces.iter().enumerate() {
        for axis in 0..2 {
            let mut b = bodies.clone();
            b[k].pos[axis] += h;
            let up = setup.evaluate(&beads, &b).0;
            b[k].pos[axis] -= 2.0 * h;
            let down = setup.evaluate(&beads, &b).0;
            let fd = -(up - down) / (2.0 * h);
            let f = force[axis];
            assert!(close(f, fd), "cylinder {k} axis {axis}: force {f} against -dE/dx {fd}");
        }
        // The coupling and the soft pair both act: the x force is the pair's plus the
        // coupling's, the y force the weight's against the coupling's.
        assert!(force.x.abs() > 1e-3 && force.y.abs() > 1e-3, "cylinder {k} feels nothing");
    }
    assert!(checked > beads.len() / 2, "only {checked} bead force components were non-trivial");
}
