//! The demonstration fixtures of the repository (fixtures/arm), read without the CLI.
#![allow(clippy::unwrap_used, dead_code)]

use std::path::Path;

use nalgebra::Point3;
use stiffness_learn::{Demo, Recordings};

/// DEMOS.csv without the CLI: columns demo,time,marker,x,y,z, sorted.
pub fn read_fixture(path: &Path) -> Recordings {
    let text = std::fs::read_to_string(path).unwrap();
    let mut demos: Vec<Demo> = Vec::new();
    let mut n_markers = 0;
    for line in text.lines().skip(1).filter(|l| !l.trim().is_empty()) {
        let v: Vec<f64> = line.split(',').map(|x| x.trim().parse().unwrap()).collect();
        let (id, time, m) = (v[0] as i64, v[1], v[2] as usize);
        n_markers = n_markers.max(m + 1);
        if demos.last().is_none_or(|d| d.id != id) {
            demos.push(Demo {
                id,
                times: vec![],
                markers: vec![],
            });
        }
        let d = demos.last_mut().unwrap();
        if d.times.last() != Some(&time) {
            d.times.push(time);
            d.markers.push(vec![]);
        }
        d.markers
            .last_mut()
            .unwrap()
            .push(Point3::new(v[3], v[4], v[5]));
    }
    Recordings { demos, n_markers }
}

pub fn fixture(name: &str) -> Recordings {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/arm")
        .join(name)
        .join("DEMOS.csv");
    read_fixture(&p)
}
