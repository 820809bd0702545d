//! `cheerios units`: a physical gel with rods on it (SI) in the model's units, and the scales
//! that map the model's outputs back (`cheerios::units::map`; docs/model.md, "Elastic
//! constants and physical units").

use std::process::ExitCode;

use super::BAD_INPUT;
use cheerios::gel::LatticeKind;
use cheerios::units::{map, Anchor, ModelChoice, Physical, UnitMap};

#[derive(clap::Args)]
pub struct UnitsArgs {
    /// The gel's shear modulus, Pa
    #[arg(long)]
    pub shear_modulus: f64,
    /// The gel layer's thickness, m
    #[arg(long)]
    pub thickness: f64,
    /// The rod's radius, m
    #[arg(long)]
    pub radius: f64,
    /// The density whose weight loads the gel, kg/m^3 (the rod's own for a rod resting on the
    /// surface; a density difference for an immersed one)
    #[arg(long)]
    pub density: f64,
    /// The gel's density, kg/m^3 (sets the time scale)
    #[arg(long, default_value_t = 1000.0)]
    pub gel_density: f64,
    /// Gravity, m/s^2
    #[arg(long, default_value_t = 9.81)]
    pub g: f64,
    /// Keep this bond stiffness K and derive rho [default: 2000]
    #[arg(long, conflicts_with = "rho")]
    pub stiffness: Option<f64>,
    /// Keep this rho and derive K instead
    #[arg(long)]
    pub rho: Option<f64>,
    /// The cylinder radius R in lattice units (sets the length scale)
    #[arg(long, default_value_t = 3.0)]
    pub model_radius: f64,
    /// Triangular or square
    #[arg(long, default_value = "triangular", value_parser = ["triangular", "square"])]
    pub lattice: String,
    /// Print the map as JSON
    #[arg(long)]
    pub json: bool,
}

pub fn units_command(args: &UnitsArgs) -> ExitCode {
    let physical = Physical {
        shear_modulus: args.shear_modulus,
        thickness: args.thickness,
        radius: args.radius,
        density: args.density,
        gel_density: args.gel_density,
        g: args.g,
    };
    let anchor = match args.rho {
        Some(rho) => Anchor::Rho(rho),
        None => Anchor::Stiffness(args.stiffness.unwrap_or(2000.0)),
    };
    let lattice = if args.lattice == "square" { LatticeKind::Square } else { LatticeKind::Triangular };
    let model = ModelChoice { lattice, radius: args.model_radius, anchor, ..Default::default() };
    let m = match map(&physical, &model) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: --{}", e.replace('_', "-"));
            return ExitCode::from(BAD_INPUT);
        }
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&m).expect("a map serialises"));
    } else {
        print_map(&m);
    }
    ExitCode::SUCCESS
}

fn print_map(m: &UnitMap) {
    println!("model (lattice units; scenario keys):");
    println!("  gel.stiffness       K   = {:.6}", m.stiffness);
    println!("  gel.depth           H   = {:.4}  ({} rows of beads)", m.depth, m.rows);
    println!("  cylinders.radius    R   = {}", m.radius);
    println!("  cylinders.rho       rho = {:.6}", m.rho);
    println!("  cylinder mass           = {:.6}  (the model's default is 1)", m.cylinder_mass);
    let c = &m.moduli;
    println!(
        "  lattice at a = {:.6}: shear modulus {:.4}, bulk {:.4}, uniaxial {:.4}, pre-stress {:.3e}",
        c.spacing, c.shear, c.bulk, c.uniaxial, c.prestress
    );
    println!("scales (multiply a model value by these):");
    println!("  length  {:.6e} m", m.length_scale);
    println!("  time    {:.6e} s", m.time_scale);
    println!("  force   {:.6e} N per m of rod", m.force_scale);
    println!("  stress  {:.6e} Pa", m.stress_scale);
    println!("  mass    {:.6e} kg per m of rod", m.mass_scale);
    println!("load number (weight per length / mu R): {:.4e}", m.load_number);
    println!(
        "elastogravity length mu / (rho_gel g): {:.4e} m (absent from the model)",
        m.elastogravity_length
    );
    for w in &m.warnings {
        println!("warning: {w}");
    }
}
