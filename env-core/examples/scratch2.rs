use env_core::prelude::*;
fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let params = Params { ei: a[0], ..Params::default() };
    let cfg =
        PlanarConfig { running_freq_hz: a[1], duration_s: a[2], crank_phase0: a[3], ..Default::default() };
    let r =
        PlanarModel::new(params, if a[4] > 0.0 { FrictionMode::Paper } else { FrictionMode::Regularized })
            .unwrap()
            .run(&cfg)
            .unwrap();
    eprintln!("{:?}", r.summary);
    println!("t,x,y,vx,vy,th0,th1,fy0,fy1,fx0,fx1,c0,c1,legor0,E");
    for i in 0..r.t.len() {
        let s = r.state[i];
        println!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.t[i],
            s[0],
            s[1],
            s[2],
            s[3],
            s[4],
            s[6],
            r.fy[i][0],
            r.fy[i][1],
            r.fx[i][0],
            r.fx[i][1],
            r.contact[i][0] as u8,
            r.contact[i][1] as u8,
            r.leg_orientation[i][0],
            r.energy[i]
        );
    }
}
