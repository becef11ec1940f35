//! The tolerance analysis (docs/tolerance.md) of the paper's public six-bar design at 0.05 cm /
//! 0.1 deg: one built linkage's sweep (the analysis's fast sweep, and the metrics' sweep it
//! reproduces), the first-order model (exact, and by central differences), and the whole
//! analysis with the default 1000 samples, left turns and both turns. Run it on one thread
//! (`RAYON_NUM_THREADS=1 cargo bench --bench tolerance`) for the one-core figure.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use steerbench::model::tolerance::{self, Adjust, FirstOrder, Sweeper, Tolerance};
use steerbench::model::{Configuration, Mechanism, Objective, ObjectiveSettings, Turns, Vehicle};

const PUBLIC_DESIGN: [f64; 6] = [8.0, 46.2289, 11.99238, 12.65971, 13.0, 296.04301];

fn analysis(c: &mut Criterion) {
    let x = Mechanism::PAPER.design_of(&PUBLIC_DESIGN);
    let box_ = Tolerance::new(0.05, 0.1);
    let mut group = c.benchmark_group("tolerance");
    group.sample_size(10);
    for turns in [Turns::Left, Turns::Both] {
        let objective = Objective::new(
            Vehicle::default(),
            &ObjectiveSettings {
                turns,
                ..ObjectiveSettings::default()
            },
            Configuration::PAPER,
        );
        let name = match turns {
            Turns::Left => "left",
            Turns::Both => "both",
        };
        let p0 = tolerance::nominal(&objective, &x);
        let linkage = tolerance::built(&objective, &p0, Adjust::Toe);
        let sweeper = Sweeper::new(&objective);
        group.bench_function(format!("built_sweep_{name}"), |b| {
            b.iter(|| sweeper.sweep(black_box(&linkage), true))
        });
        group.bench_function(format!("built_sweep_metrics_{name}"), |b| {
            b.iter(|| tolerance::error_of(&objective, black_box(&linkage)))
        });
        group.bench_function(format!("first_order_exact_{name}"), |b| {
            b.iter(|| FirstOrder::exact(&objective, black_box(&x), Adjust::Toe))
        });
        group.bench_function(format!("first_order_differences_{name}"), |b| {
            b.iter(|| FirstOrder::of(&objective, black_box(&x), Adjust::Toe))
        });
        group.bench_function(format!("analyse_{name}"), |b| {
            b.iter(|| tolerance::analyse(&objective, black_box(&x), &box_, 1))
        });
    }
    group.finish();
}

criterion_group!(benches, analysis);
criterion_main!(benches);
