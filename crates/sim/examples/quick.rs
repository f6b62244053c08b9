use pancat_sim::*;
fn main() {
    let text = std::fs::read_to_string(std::env::args().nth(1).unwrap()).unwrap();
    let mut spec = SystemSpec::from_json(&text).unwrap();
    for v in [135.0, 150.0, 170.0, 172.0, 175.0, 180.0] {
        spec.speed_kmh = v;
        let sys = System::from_spec(&spec).unwrap();
        let t = std::time::Instant::now();
        let r = simulate(&sys, &RunOptions::default()).unwrap();
        let m = &r.pantographs[0];
        println!("{v}: dF={:.2} min={:.2} max={:.2} peak t={:.3} x={:.2} y={:.4} seps={} {:?} ({:?})", m.delta_f, m.min_force, m.max_force, m.peak_uplift.time, m.peak_uplift.position, m.peak_uplift.displacement, m.separations.count, r.status, t.elapsed());
    }
    let sys = System::from_spec(&spec).unwrap();
    println!("f1 = {:.4} Hz, fN = {:.3} Hz, warn {:?}, limit {:?}", sys.modes.omega[0]/6.2832, sys.modes.omega.last().unwrap()/6.2832, sys.warnings, sys.stability_limit());
}
