//! The figures of the report, one module each. Every figure is a function from the
//! validated input to the SVG text.

pub(crate) mod alignment;
pub(crate) mod arms;
pub(crate) mod demos;
pub(crate) mod heat;
pub(crate) mod joints;
pub(crate) mod proximal;
pub(crate) mod reproduction;
pub(crate) mod space;
pub(crate) mod stiffness;
pub(crate) mod tubes;

use crate::input::ReportInput;
use crate::plot::Drawn;

/// One figure: its file stem, its heading, the text under it, and how to draw it.
pub(crate) struct FigureSpec {
    /// File stem: the figure is written to `figures/<name>.svg`.
    pub name: &'static str,
    /// Heading on the page.
    pub title: &'static str,
    /// What the figure shows and how to read it (HTML).
    pub caption: &'static str,
    /// Draws the SVG.
    pub draw: fn(&ReportInput) -> Drawn<String>,
}

/// All figures, in page order.
pub(crate) const FIGURES: [FigureSpec; 7] = [
    FigureSpec {
        name: "demos_cartesian",
        title: "The demonstrations",
        caption: demos::CAPTION,
        draw: demos::draw,
    },
    FigureSpec {
        name: "joint_surfaces",
        title: "Joint-variable surfaces and the Gaussian mixture",
        caption: joints::CAPTION,
        draw: joints::draw,
    },
    FigureSpec {
        name: "gmr_tubes",
        title: "GMR mean and variability at fixed arm positions",
        caption: tubes::CAPTION,
        draw: tubes::draw,
    },
    FigureSpec {
        name: "stiffness_maps",
        title: "Stiffness maps over task time and arm position",
        caption: stiffness::CAPTION,
        draw: stiffness::draw,
    },
    FigureSpec {
        name: "arm_stiffness",
        title: "Arm configurations coloured by stiffness",
        caption: arms::CAPTION,
        draw: arms::draw,
    },
    FigureSpec {
        name: "proximal_distal",
        title: "Proximal and distal stiffness over time",
        caption: proximal::CAPTION,
        draw: proximal::draw,
    },
    FigureSpec {
        name: "reproduction",
        title: "Reproduction by the learned controller",
        caption: reproduction::CAPTION,
        draw: reproduction::draw,
    },
];
