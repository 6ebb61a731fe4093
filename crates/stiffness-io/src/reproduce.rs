//! `reproduce`: the learned controller driving the arm, for every front end
//! that runs it (`stiffness reproduce`, the Python package's
//! `Model.reproduce`): the perturbation parsed and checked against the
//! model and the memory limit, the run, its rows `time, marker, x, y, z`
//! and the numbers of its summary.
//!
//! ```
//! use stiffness_io::reproduce::{System, parse_perturbation};
//!
//! let p = parse_perturbation("theta_y=0.2@0.5:1", System::Time)?;
//! assert!(p.is_localised());
//! // The static system refuses a link range or an onset.
//! assert!(parse_perturbation("theta_y=0.2@0.5:1", System::ArmIndex).is_err());
//! # Ok::<(), stiffness_io::Error>(())
//! ```

use std::path::{Path, PathBuf};

use stiffness_learn::ranges::Bounds;
use stiffness_learn::{LearnError, Model, Perturbation, Trajectory};

use crate::memory::{self, Limit};
use crate::naming::Naming;
use crate::show::show;
use crate::{Error, Result};

/// Range of a perturbation's angles (theta_x, theta_y, theta_z), radians.
pub const ANGLE: Bounds = Bounds::closed(-std::f64::consts::PI, std::f64::consts::PI);
/// Range of a perturbation's `dl`, as a fraction of a link's rest length
/// L0/N (every link keeps a positive length).
pub const DL_FRACTION: Bounds = Bounds::open(-0.5, 0.5);

/// Which controller runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum System {
    /// Time-directed: the arm driven over time from its initial shape.
    Time,
    /// Arm-index-directed: at every grid time the static pose integrated
    /// from the base.
    ArmIndex,
}

impl System {
    /// Both systems.
    pub const ALL: [Self; 2] = [Self::Time, Self::ArmIndex];

    /// The name the command line and the summary use: `time`, `arm-index`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Time => "time",
            Self::ArmIndex => "arm-index",
        }
    }
}

fn learn_error(e: LearnError) -> Error {
    if e.is_input_error() {
        Error::input(e)
    } else {
        Error::other(e)
    }
}

/// Parses a perturbation (`NAME=VALUE[,NAME=VALUE...][@S0:S1][@t=T]`) and
/// refuses a link range or an onset on [`System::ArmIndex`]. The parser's
/// messages name the command line's option `--perturb`.
pub fn parse_perturbation(spec: &str, system: System) -> Result<Perturbation> {
    let p: Perturbation = spec.parse().map_err(learn_error)?;
    if system == System::ArmIndex && p.is_localised() {
        return Err(Error::input(stiffness_learn::STATIC_LOCALISED));
    }
    Ok(p)
}

/// The perturbation against the model, before the run: its angles within
/// [`ANGLE`], its `dl` within [`DL_FRACTION`] of the model's link rest
/// length, and the memory of the trajectory within `limit`; messages name
/// the option `perturb` as `naming` does.
pub fn check_perturbation(
    p: &Perturbation,
    model: &Model,
    limit: &Limit,
    naming: Naming,
) -> Result<()> {
    let option = naming.option("perturb");
    for (name, v) in ["theta_x", "theta_y", "theta_z"]
        .iter()
        .zip(&p.offsets[..3])
    {
        if !ANGLE.contains_real(*v) {
            return Err(Error::input(format!(
                "{option} {name}={} is out of range: must be {} rad",
                show(*v),
                ANGLE.text()
            )));
        }
    }
    let link = model.rest_length() / model.links().max(1) as f64;
    let dl = p.offsets[3];
    if !DL_FRACTION.contains_real(dl / link) {
        return Err(Error::input(format!(
            "{option} dl={} is out of range: must be {} times the model's link rest length \
             ({link} m), so that every link keeps a positive length",
            show(dl),
            DL_FRACTION.text()
        )));
    }
    limit.check(
        &format!(
            "the model's {} grid times with {} markers",
            model.grid_t().len(),
            model.markers()
        ),
        memory::reproduce(model.grid_t().len(), model.markers(), model.links()),
        naming,
    )
}

/// A run of the controller and the unperturbed run it is compared with.
#[derive(Debug, Clone)]
pub struct Reproduction {
    /// The perturbed run (as asked).
    pub run: Trajectory,
    /// The unperturbed time-directed run.
    pub mean: Trajectory,
}

/// Runs the controller of `system` on `model` with the perturbation `p`,
/// and the unperturbed time-directed run; `source` names the model in the
/// message of a model whose gains drive the arm away (one edited by hand:
/// a learned model does not diverge).
pub fn run(model: &Model, p: &Perturbation, system: System, source: &str) -> Result<Reproduction> {
    let model_error = |e: LearnError| match e {
        LearnError::NonFinite { .. } => Error::input(format!(
            "{source}: {e}: the model's gains drive the arm away (a model edited by hand?)"
        )),
        e => learn_error(e),
    };
    let run = match system {
        System::Time => stiffness_learn::reproduce(model, p).map_err(model_error)?,
        System::ArmIndex => stiffness_learn::reproduce_static(model, p).map_err(model_error)?,
    };
    let mean = stiffness_learn::reproduce(model, &Perturbation::default()).map_err(model_error)?;
    Ok(Reproduction { run, mean })
}

impl Reproduction {
    /// The rows of the trajectory's CSV, one per (time, marker): time (s),
    /// marker (0 the base), x, y, z (m).
    pub fn rows(&self) -> Vec<[f64; 5]> {
        let t = &self.run;
        let markers = t.markers.first().map_or(0, Vec::len);
        let mut rows = Vec::with_capacity(t.time_s.len() * markers);
        for (&time, at) in t.time_s.iter().zip(&t.markers) {
            for (k, p) in at.iter().enumerate() {
                rows.push([time, k as f64, p[0], p[1], p[2]]);
            }
        }
        rows
    }

    /// Root mean square distance of every marker at every time from the
    /// unperturbed run (m).
    pub fn rmse_from_unperturbed(&self) -> f64 {
        let mut sq = 0.0;
        let mut n = 0usize;
        for (i, run) in self.run.markers.iter().enumerate() {
            for (k, p) in run.iter().enumerate() {
                if let Some(q) = self.mean.markers.get(i).and_then(|v| v.get(k)) {
                    sq += (0..3).map(|c| (p[c] - q[c]).powi(2)).sum::<f64>();
                    n += 1;
                }
            }
        }
        (sq / n.max(1) as f64).sqrt()
    }

    /// Distance of the tip at the end from the unperturbed run's (m).
    pub fn final_tip_error(&self) -> f64 {
        let last = |t: &Trajectory| {
            t.markers
                .last()
                .and_then(|m| m.last())
                .copied()
                .unwrap_or([0.0; 3])
        };
        let (a, b) = (last(&self.run), last(&self.mean));
        (0..3).map(|c| (a[c] - b[c]).powi(2)).sum::<f64>().sqrt()
    }
}

/// Where `reproduce --out TRAJ.csv` puts its figure: `TRAJ.svg` beside it
/// (`TRAJ.svg.figure.svg` if the output itself ends in `.svg`).
pub fn figure_path(out: &Path) -> PathBuf {
    let svg = out.with_extension("svg");
    if svg == out {
        let mut name = out.as_os_str().to_owned();
        name.push(".figure.svg");
        PathBuf::from(name)
    } else {
        svg
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_reproduce_figure_sits_beside_its_csv() {
        assert_eq!(
            figure_path(Path::new("out/traj.csv")),
            Path::new("out/traj.svg")
        );
        assert_eq!(figure_path(Path::new("traj")), Path::new("traj.svg"));
        assert_eq!(
            figure_path(Path::new("t.svg")),
            Path::new("t.svg.figure.svg")
        );
    }

    #[test]
    fn systems_are_named_as_the_option_values() {
        let names: Vec<_> = System::ALL.iter().map(|s| s.name()).collect();
        assert_eq!(names, ["time", "arm-index"]);
        let e = parse_perturbation("theta_x=0.1@t=0.5", System::ArmIndex).unwrap_err();
        assert!(e.is_input() && e.message().contains("--system time only"));
        assert!(parse_perturbation("theta_q=1", System::Time).is_err());
    }
}
