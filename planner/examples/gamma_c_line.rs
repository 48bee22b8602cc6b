//! Plans `paper-default` (or a built-in named first) at Γ_c = 10..13 and prints, per point, the
//! verified energy split, the kept candidate and its stand-off radii: what moves along Γ_c.
//!
//! `cargo run --release -p planner --example gamma_c_line -- paper-default [horizontal] [gst_db]`
//!
//! `gst_db` sets Γ_s^total (dB). Every candidate is listed with P3's estimate, the probed
//! figure and its planned energy: a looser Γ_c that plans dearer than a tighter one (issue 14's
//! known gap) shows where the two part (the stand-off radii sit at the link's reach, which grows
//! as Γ_c falls).

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map_or("paper-default", String::as_str);
    let mut base = match scenarios::builtin(name) {
        Ok(b) => b.scenario,
        Err(e) => {
            eprintln!("{name}: {e}");
            std::process::exit(2);
        }
    };
    if args.iter().any(|a| a == "horizontal") {
        base.params.array = models::params::ArrayGeometry::Horizontal;
    }
    if let Some(gst) = args.iter().skip(1).find_map(|a| a.parse::<f64>().ok()) {
        base.params.gamma_s_total_db = gst;
    }
    for gc in [10.0, 11.0, 12.0, 13.0] {
        let mut s = base.clone();
        s.params.gamma_c = gc;
        let m = match planner::plan(&s) {
            Ok(m) => m,
            Err(e) => {
                println!("Γ_c {gc:4.1}: {e}");
                continue;
            }
        };
        let r = planner::verify(&s, &m.plan);
        let e = &r.energy_kj;
        let kept = m
            .candidates
            .iter()
            .find(|c| c.chosen)
            .map_or("-", |c| &c.label);
        let st = &m.hover.standoff;
        let mean = st.iter().sum::<f64>() / st.len().max(1) as f64;
        println!(
            "Γ_c {gc:4.1}: {:7.2} kJ (UAV {:6.2}, radio {:5.2}, USV {:5.2}) slots {} hover {} kept {kept}, stand-off mean {mean:5.1} m",
            e.total,
            e.uav_propulsion,
            e.uav_radio,
            e.usv,
            m.hover.total_slots(),
            m.hover.points.iter().map(|p| p.hover_slots).sum::<usize>(),
        );
        for c in &m.candidates {
            println!("    {c}");
        }
        println!(
            "    stand-offs {:?}",
            st.iter().map(|r| r.round() as i64).collect::<Vec<_>>()
        );
    }
}
