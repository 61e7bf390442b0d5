//! `seda section`: 2-D added mass and damping of one section (Ursell–Tasai
//! multipoles); the report is [`seda::strip::section_report::SectionReport`].

use super::{Failure, frequencies, positive, usage};
use clap::Args;
use seda::output::OutputSet;
use seda::strip::section::Mapping;
use seda::strip::section_report::SectionReport;
use std::path::PathBuf;

#[derive(Args)]
pub struct SectionArgs {
    /// A Lewis form from --beam, --draft, --area-coefficient.
    #[arg(long)]
    lewis: bool,
    /// Beam B (m).
    #[arg(long)]
    beam: Option<f64>,
    /// Draught T (m).
    #[arg(long, alias = "draught")]
    draft: Option<f64>,
    /// Area coefficient σ = S/(B T).
    #[arg(long)]
    area_coefficient: Option<f64>,
    /// Or a mapping: half-breadth at the waterline (m) …
    #[arg(long)]
    half_breadth: Option<f64>,
    /// … and its coefficients a1,a3,a5,… (Beukelman Table 1).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    coefficients: Vec<f64>,
    /// Frequency ω (rad/s); repeatable.
    #[arg(long)]
    omega: Vec<f64>,
    /// Sweep FROM:TO:STEP of ω (rad/s), inclusive.
    #[arg(long, value_name = "FROM:TO:STEP")]
    sweep: Option<String>,
    /// Water density (kg/m³).
    #[arg(long, default_value_t = 1000.0)]
    rho: f64,
    /// Gravity (m/s²).
    #[arg(long, default_value_t = 9.80665)]
    g: f64,
    /// Print the coefficients as JSON on stdout instead of a table (per frequency; the mapping and conventions).
    #[arg(long)]
    json: bool,
    /// Write the added mass and damping against frequency (SVG), non-dimensional.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// Also sway and roll (about the waterline at the centre plane): m22 m24 m42 m44, N22 … N44.
    #[arg(long)]
    sway_roll: bool,
}

pub fn section(a: &SectionArgs) -> Result<(), Failure> {
    let mut outputs = OutputSet::new();
    outputs.declare_all(&a.plot)?;
    // every number by its flag, before any is used
    for (flag, v, what) in [
        ("--beam", a.beam, "the beam in m"),
        ("--draft", a.draft, "the draught in m"),
        (
            "--area-coefficient",
            a.area_coefficient,
            "the area coefficient S/(B T)",
        ),
        ("--half-breadth", a.half_breadth, "the half-breadth in m"),
        ("--rho", Some(a.rho), "the water density in kg/m³"),
        ("--g", Some(a.g), "gravity in m/s²"),
    ] {
        if let Some(v) = v {
            positive(flag, v, what)?;
        }
    }
    if let Some(c) = a.coefficients.iter().find(|c| !c.is_finite()) {
        return Err(usage(format!(
            "--coefficients {c}: the mapping coefficients a1,a3,… must be finite numbers"
        )));
    }
    let map = if a.lewis {
        let (Some(b), Some(t), Some(s)) = (a.beam, a.draft, a.area_coefficient) else {
            return Err(usage(
                "--lewis needs --beam B --draft T --area-coefficient σ".into(),
            ));
        };
        Mapping::lewis(b, t, s).map_err(Failure::classified)?
    } else if let Some(h) = a.half_breadth {
        Mapping::from_coefficients(h, &a.coefficients).map_err(Failure::classified)?
    } else {
        return Err(usage(
            "give a section: --lewis --beam B --draft T --area-coefficient σ, or --half-breadth Y --coefficients a1,a3,…".into(),
        ));
    };
    if !map.is_regular() {
        return Err(usage(format!(
            "the mapping (M = {:.5} m, a = {:?}) has loops or crosses the centre plane: it is not a ship section",
            map.m, map.a
        )));
    }
    let omegas = frequencies(&a.omega, &a.sweep)?;
    let report = SectionReport::compute(&map, &omegas, a.rho, a.g, a.sway_roll)
        .map_err(Failure::classified)?;
    if let Some(plot) = &a.plot {
        let svg = report.svg().map_err(Failure::classified)?;
        outputs.stage(plot, svg.as_bytes())?;
    }
    outputs.commit()?;
    if let Some(plot) = &a.plot {
        eprintln!("section coefficients → {}", plot.display());
    }
    if a.json {
        super::print_document(
            seda::json::schema::SECTION,
            seda::json::units([
                ("beam", "m"),
                ("draught", "m"),
                ("area_coefficient", "1"),
                ("mapping.M", "m"),
                ("mapping.a", "1"),
                ("added_mass_infinite_frequency", "kg/m"),
                ("frequencies[].omega", "rad/s"),
                ("frequencies[].xi", "1"),
                ("frequencies[].added_mass", "kg/m"),
                ("frequencies[].damping", "N s/m²"),
                ("frequencies[].added_mass_coefficient", "1"),
                ("frequencies[].damping_coefficient", "1"),
                ("frequencies[].wave_ratio", "m/m"),
                ("sway_roll[].omega", "rad/s"),
                ("sway_roll[].m22", "kg/m"),
                ("sway_roll[].m24", "kg"),
                ("sway_roll[].m42", "kg"),
                ("sway_roll[].m44", "kg m"),
                ("sway_roll[].N22", "N s/m²"),
                ("sway_roll[].N24", "N s/m"),
                ("sway_roll[].N42", "N s/m"),
                ("sway_roll[].N44", "N m s/m"),
                ("sway_roll[].wave_ratio_sway", "m/m"),
                ("sway_roll[].wave_ratio_roll_per_rad", "m/rad"),
            ]),
            &report,
            &[],
            true,
        );
    } else {
        out!("{report}");
    }
    Ok(())
}
