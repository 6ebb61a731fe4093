//! The figures of the report, one module each. Every figure is a function from the
//! validated input to the SVG text, with a caption written for that input.

pub(crate) mod alignment;
pub(crate) mod arm3d;
pub(crate) mod arms;
pub(crate) mod curves;
pub(crate) mod demos;
pub(crate) mod gmm_joints;
pub(crate) mod heat;
pub(crate) mod joint_stiffness;
pub(crate) mod joints;
pub(crate) mod phase;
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
    /// What the figure shows and how to read it (plain text, escaped on the page).
    pub caption: fn(&ReportInput) -> String,
    /// Draws the SVG.
    pub draw: fn(&ReportInput) -> Drawn<String>,
}

/// All figures, in page order.
pub(crate) const FIGURES: [FigureSpec; 10] = [
    FigureSpec {
        name: "demos_cartesian",
        title: "The demonstrations",
        caption: demos::caption,
        draw: demos::draw,
    },
    FigureSpec {
        name: "arm_3d",
        title: "The arm and its frames",
        caption: arm3d::caption,
        draw: arm3d::draw,
    },
    FigureSpec {
        name: "joint_surfaces",
        title: "Joint-variable surfaces and the Gaussian mixture",
        caption: joints::caption,
        draw: joints::draw,
    },
    FigureSpec {
        name: "gmm_joints",
        title: "The Gaussian mixture over the demonstrations",
        caption: gmm_joints::caption,
        draw: gmm_joints::draw,
    },
    FigureSpec {
        name: "gmr_tubes",
        title: "GMR mean and variability at fixed arm positions",
        caption: tubes::caption,
        draw: tubes::draw,
    },
    FigureSpec {
        name: "stiffness_maps",
        title: "Variability and stiffness over task time and arm position",
        caption: stiffness::caption,
        draw: stiffness::draw,
    },
    FigureSpec {
        name: "arm_stiffness",
        title: "Arm configurations coloured by stiffness",
        caption: arms::caption,
        draw: arms::draw,
    },
    FigureSpec {
        name: "proximal_distal",
        title: "Proximal and distal stiffness over time",
        caption: proximal::caption,
        draw: proximal::draw,
    },
    FigureSpec {
        name: "joint_stiffness",
        title: "Stiffness of each joint variable",
        caption: joint_stiffness::caption,
        draw: joint_stiffness::draw,
    },
    FigureSpec {
        name: "reproduction",
        title: "Reproduction by the learned controller",
        caption: reproduction::caption,
        draw: reproduction::draw,
    },
];
