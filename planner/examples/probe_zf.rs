//! Debug probe: zero-forcing sensing beam vs P6.
use models::array::{CVector, inner, power, steering};
use models::channel::{at_altitude, comm_channel, on_water};
use models::signal::{hovering_comm_sinr, mrt_beam, sensing_sinr_mrc};
use models::thresholds::comm_power_for_distance;
use nalgebra::Vector2;
use num_complex::Complex64;
use planner::stage::beams::{Budget, ScheduledTarget, solve_slot};
fn main() {
    let p = models::Params {
        beta_dbm: 11.79,
        ..Default::default()
    };
    let q2 = Vector2::new(150.0, 150.0);
    let q = at_altitude(&p, &q2);
    let usv = q2 + Vector2::new(0.0, 0.7);
    let t = q2 + Vector2::new(60.0, 0.0);
    let au = steering(p.array, 4, &q, &on_water(&usv));
    let at = steering(p.array, 4, &q, &on_water(&t));
    // ZF: project a_t orthogonal to a_u.
    let proj = &at - &au * (inner(&au, &at) / Complex64::from(power(&au)));
    let unit = &proj * Complex64::from(1.0 / power(&proj).sqrt());
    let s1 = sensing_sinr_mrc(&p, &q, &t, &unit, &[]);
    let pz = 7.9 / s1;
    let v = &unit * Complex64::from(pz.sqrt());
    let d = models::signal::distance(&q, &usv);
    let w = mrt_beam(&au, comm_power_for_distance(&p, d));
    let h = comm_channel(&p, &q, &usv, Complex64::new(1.0, 0.0));
    println!(
        "rho={:.4} zf sensing power {pz:.2} W comm {:.2} W, comm sinr {:.1}, sens {:.2}",
        inner(&au, &at).norm_sqr() / 16.0,
        power(&w),
        hovering_comm_sinr(&p, &h, &w, &[&v]),
        sensing_sinr_mrc(&p, &q, &t, &v, &[])
    );
    let st = ScheduledTarget {
        index: 0,
        position: t,
        sinr: 7.9,
    };
    let b = solve_slot(&p, &q, &usv, &[st], Budget::Soft { penalty: 1e3 }).unwrap();
    let b2 = solve_slot(&p, &q, &usv, &[st], Budget::Hard);
    println!(
        "P6 soft power {:.2} excess {:.2}; hard: {:?}",
        b.power,
        b.excess,
        b2.map(|x| x.power)
    );
    let _: &CVector = &v;
}
