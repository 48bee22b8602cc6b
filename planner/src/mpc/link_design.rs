//! How a slot's communication beam is designed against the link's fading ([`LinkDesign`]),
//! and the parameters the replanner designs it with: Γ_c raised by a position margin, the
//! link's noise divided by the design gain `x` (the beams then meet Γ_c at `|ι|² = x`,
//! [`models::fading::noise_scaled_params`]; `docs/model.md` §14). The flying beam, the hover
//! ladder ([`super::rungs`]) and closing in all design with these.

use models::Params;
use models::fading::{LinkBelief, noise_scaled_params};

/// How a slot's communication beam was designed against the link's fading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkDesign {
    /// The gain `|ι|²` at which the beams meet Γ_c (with the position margin on top).
    pub design_gain: f64,
    /// The probability, under the belief, of the gain falling below `design_gain`: ε, or more
    /// when `p_max` bound (rule steps 3-5 of the module documentation).
    pub outage: f64,
    /// The fading margin: the belief's mean gain over the design gain (dB).
    pub margin_db: f64,
    /// Fraction of the slot's scheduled sensing SINR kept (1: all of it).
    pub sensing_kept: f64,
    /// `p_max` could not cover the outage-bounded link with all of the slot's sensing.
    pub power_bound: bool,
    /// The hover is lengthened by this slot (rule step 3 of the module documentation): the
    /// simulator flies the same plan slot again next, and the mission runs a slot behind the
    /// plan from here on (see [`super::Mpc::extend_hover`]).
    pub extends_hover: bool,
    /// The link could not close in this slot even alone at `p_max` (at the belief's median
    /// gain): the slot's power went to sensing instead (rule step 2 of the module
    /// documentation).
    pub link_lost: bool,
    /// How far (m) the UAV's set-point closed in on the USV's for this slot's link
    /// (the module documentation's *Closing in*); 0 when it did not.
    pub closed_in: f64,
}

impl LinkDesign {
    /// Beams designed for the gain `x` under `belief`, nothing traded.
    pub(super) fn at(belief: &LinkBelief, x: f64) -> LinkDesign {
        LinkDesign {
            design_gain: x,
            outage: belief.gain_cdf(x),
            margin_db: 10.0 * (belief.mean_gain() / x).log10(),
            sensing_kept: 1.0,
            power_bound: false,
            extends_hover: false,
            link_lost: false,
            closed_in: 0.0,
        }
    }

    /// Beams designed for the ε-quantile `x` of the belief: the outage probability is ε.
    pub(super) fn bounded(belief: &LinkBelief, x: f64, outage: f64) -> LinkDesign {
        let outage = if belief.variance > 0.0 { outage } else { 0.0 };
        LinkDesign {
            outage,
            ..LinkDesign::at(belief, x)
        }
    }

    /// The offline plan's beams, designed for ι = 1.
    pub fn offline(belief: &LinkBelief) -> LinkDesign {
        LinkDesign::at(belief, 1.0)
    }
}

/// Parameters with a link margin (dB) applied to Γ_c.
pub(super) fn margined(params: &Params, margin_db: f64) -> Params {
    let mut p = params.clone();
    let snr = p.comm_snr_threshold() * 10f64.powf(margin_db / 10.0);
    p.gamma_c = (1.0 + snr).log2();
    p
}

/// Parameters with a link margin (dB) on Γ_c and the link's noise divided by the design gain
/// `x` (the beams then meet Γ_c at `|ι|² = x`).
pub(super) fn designed(params: &Params, margin_db: f64, x: f64) -> Params {
    noise_scaled_params(&margined(params, margin_db), x)
}
