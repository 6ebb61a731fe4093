//! How a message names an option: as the command line's `--grid-t`, or as
//! the Python package's keyword `grid_t`. The checks shared by both (memory
//! estimate, recordings against the settings, dropped rows, perturbations,
//! threads) take a [`Naming`] so that each front end's messages use its
//! own names and otherwise the same words.
//!
//! ```
//! use stiffness_io::naming::Naming;
//!
//! assert_eq!(Naming::Cli.option("grid_t"), "--grid-t");
//! assert_eq!(Naming::Python.option("grid_t"), "grid_t");
//! assert_eq!(Naming::Cli.usage("max_memory", "SIZE"), "--max-memory SIZE");
//! assert_eq!(Naming::Python.usage("max_memory", "SIZE"), "max_memory=SIZE");
//! ```

/// The front end whose option names a message uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Naming {
    /// The command line: `--grid-t`.
    Cli,
    /// The Python package's keywords: `grid_t`.
    Python,
}

impl Naming {
    /// The name of the option `key` (given in snake case, `grid_t`).
    pub fn option(self, key: &str) -> String {
        match self {
            Self::Cli => format!("--{}", key.replace('_', "-")),
            Self::Python => key.to_string(),
        }
    }

    /// How to give the option a value: `--max-memory SIZE` or
    /// `max_memory=SIZE`.
    pub fn usage(self, key: &str, value: &str) -> String {
        match self {
            Self::Cli => format!("{} {value}", self.option(key)),
            Self::Python => format!("{key}={value}"),
        }
    }
}
