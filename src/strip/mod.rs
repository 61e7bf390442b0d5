//! Strip theory (REFERENCE §2; Beukelman, ISP 17; Hallberg App. 6): the
//! frequency-domain back end that computes reference coefficients from a
//! hull and hands them to a diagram as pot settings.
//!
//! Data flow: [`hullfile`] (YAML offsets or mapping coefficients, with
//! positioned validation) → [`hull::Hull`] (stations, contours,
//! hydrostatics) → [`section`] (conformal mapping: Lewis forms, close
//! fits) → [`multipole`] (Ursell–Tasai 2-D heave added mass and damping,
//! using [`e1`], the complex exponential integral) → [`theory`]
//! (Gerritsma–Beukelman version I strip integration about the CG, wave
//! force with the Smith correction, RAOs) → [`report`] (JSON, tables,
//! pots in kp–m–s, coefficient pictures). [`nonlinear`] fits Hallberg's
//! eq. 32 polynomial hydrostatics to the exact immersed hull.
//!
//! Entry point: [`theory::StripModel::from_hull`] then
//! [`theory::StripModel::sweep`].

pub mod e1;
pub mod hull;
pub mod hullfile;
pub mod multipole;
pub mod nonlinear;
pub mod report;
pub mod section;
pub mod section_report;
pub mod theory;
