//! render() at the pipeline's size: nt = 100, ns = 50, 8 demonstrations.
#![allow(missing_docs)]

use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use stiffness_report::{ReportInput, render};

fn bench(c: &mut Criterion) {
    let mut group = c.benchmark_group("render");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(4));
    for (nt, ns, demos) in [(100, 50, 8), (50, 20, 8)] {
        let input = ReportInput::example(nt, ns, demos);
        group.bench_function(format!("nt{nt}_ns{ns}_demos{demos}"), |b| {
            b.iter(|| render(std::hint::black_box(&input)))
        });
    }
    group.finish();
    let report = render(&ReportInput::example(100, 50, 8));
    if let Ok(r) = report {
        let svg: usize = r.files.iter().map(|(_, f)| f.len()).sum();
        eprintln!(
            "report.html {:.2} MB, figures {:.2} MB",
            r.html.len() as f64 / 1e6,
            svg as f64 / 1e6
        );
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
