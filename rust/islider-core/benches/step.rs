//! Per-step costs: `cargo bench -p islider-core --bench step`.
//! - the right-hand side of eq. (43) in each stage (scalar kernel),
//! - one scalar RK4 grid step (4 right-hand sides + bookkeeping),
//! - one lockstep grid step of a full SIMD group (reported per design).

use criterion::{black_box, criterion_group, criterion_main, Criterion, Throughput};
use islider_core::batch::isa::Isa;
use islider_core::batch::kernels;
use islider_core::metrics::sink::MetricsSink;
use islider_core::RunSpec;
use islider_core::*;
use islider_core::{RunOptions, Stepper};

fn model() -> Model {
    Model::new(
        &Params::default(),
        0.0565,
        Cylinder::Spring,
        Mechanism::Intermittent,
    )
    .expect("paper design is feasible")
}

fn bench(c: &mut Criterion) {
    let m = model();
    let drive = Drive::default();
    let st = Stepper::new(&m, drive, Impact::Plastic);
    let mut g = c.benchmark_group("rhs");
    for (stage, theta) in [(1u8, 0.3), (2, 3.0), (3, 1.5)] {
        let mut y = [0.0; islider_core::solver::state::NY];
        y[..3].copy_from_slice(&[theta, 60.0, 30.0]);
        g.bench_function(format!("stage{stage}"), |b| {
            b.iter(|| st.rhs(stage, black_box(&y)))
        });
    }
    g.finish();

    // one grid step, amortised over a 0.1 s run (1000 steps, ~5 stage changes)
    let steps = 1000u64;
    let opts = RunOptions {
        t_end: 0.1,
        dt: 1e-4,
        theta0: 0.0,
        omega0: 60.0,
        ..Default::default()
    };
    let mut g = c.benchmark_group("rk4_step");
    g.throughput(Throughput::Elements(steps));
    g.bench_function("scalar", |b| {
        b.iter(|| {
            let mut sink = MetricsSink::default();
            st.run(black_box(&opts), &mut sink).expect("run");
            sink.finish()
        })
    });
    let isa = Isa::current();
    let (name, width) = (isa.name(), isa.lanes());
    let models: Vec<Model> = (0..width)
        .map(|i| {
            let p = Params {
                d: 0.15 + 0.002 * i as f64,
                ..Params::default()
            };
            Model::new(&p, 0.0565, Cylinder::Spring, Mechanism::Intermittent).expect("feasible")
        })
        .collect();
    let spec = RunSpec {
        drive,
        opts: RunOptions {
            cylinder: Cylinder::Spring,
            mechanism: Mechanism::Intermittent,
            ..opts
        },
    };
    g.throughput(Throughput::Elements(steps * width as u64));
    g.bench_function(format!("lockstep_{name}_x{width}"), |b| {
        b.iter(|| kernels::run_group(black_box(&models), &spec, None))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
