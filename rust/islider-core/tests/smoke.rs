use islider_core::*;

#[test]
fn smoke_dc_startup() {
    let p = Params::default();
    let drive = Drive::default();
    let model = Model::new(&p, drive.jm(), Cylinder::Spring, Mechanism::Intermittent).unwrap();
    let opts = Options { t_end: 1.4, dt: 1e-4, ..Default::default() };
    let r = integrator::simulate(&model, &drive, &opts).unwrap();
    let n = r.series.t.len();
    println!("theta {:?}", model.geom.theta.map(f64::to_degrees));
    println!("n {n} omega_end {} events {}", r.series.omega[n - 1], r.series.events.len());
    println!("closure {}", r.series.closure());
    println!("wm {}", r.series.w_motor[n - 1]);
    println!("{:#?}", r.metrics);
    for e in r.series.events.iter().take(6) {
        println!("{e:?}");
    }
}
