//! A hover slot's beams as a ladder of named rungs: the rule of the module documentation of
//! [`crate::mpc`] for a slot whose `p_max` cannot cover the link at ε together with all of its
//! sensing, one [`HoverRung`] per design it tries, each giving up a little more than the one
//! before. [`Ladder::design`] tries them in the order of [`HoverRung::LADDER`] and says which
//! served the slot; [`HoverRung::LeastExcess`], over the budget, is the floor.
//!
//! Every rung solves P6 (`crate::stage::beams`, the paper's (P6) for one slot) for the UAV at
//! its hover point and the USV's predicted position, the communication constraint at a design
//! gain `x` of the link's fading (`docs/model.md` §14: the noise divided by `x`, so the beams
//! meet Γ_c at `|ι|² = x`) and Γ_c raised by a position margin; the rungs differ in the gain,
//! the margin and the sensing shares they keep. A rung serves the slot when its P6 fits
//! `p_max` (a hard budget); the rung that does not fit gives way to the next.
//!
//! The last rungs ([`HoverRung::ScaleEveryShare`], [`HoverRung::SenseNothing`],
//! [`HoverRung::LinkAlone`]) are reached only where the earlier solves fail for other reasons
//! than the budget (a P6 the solver does not finish, a USV beyond even a free link's reach):
//! with the budget alone, a slot whose last shares do not fit is given to sensing first
//! ([`HoverRung::SenseForLastShares`]), which fits whenever the link's constraint at
//! [`ReplannerOptions::lost_link_gain`] does.

use super::link_design::{LinkDesign, designed};
use crate::conic::SolveError;
use crate::stage::beams::{Budget, ScheduledTarget, SlotBeams, solve_slot, solve_slot_robust};
use crate::stage::hovering::EXCESS_PENALTY;
use models::fading::LinkBelief;
use models::{Params, ReplannerOptions};
use nalgebra::{Vector2, Vector3};
use std::cell::OnceCell;

/// A rung of the hover slot's ladder ([`HoverRung::LADDER`]): what the slot's beams give up.
/// The step numbers are those of the rule in the module documentation of [`crate::mpc`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum HoverRung {
    /// Step 0, under fading only: targets with later slots in the hover take up to their
    /// whole remaining requirement now (the options' `sense_ahead` fractions of the way, in
    /// order), beside the link at ε and the full position margin, so that a fade later in the
    /// hover finds less to do. Gives up nothing.
    SenseAhead,
    /// Step 1: the slot's sensing as scheduled, the link at ε with the full position margin
    /// (`link_margin_db`) and robust to the USV's radial tracking error (`usv_tolerance`):
    /// the design of a slot that trades nothing.
    Robust,
    /// Step 1: the robust design does not fit; the position margins (`position_margins_db`,
    /// each at most `link_margin_db`) are tried in order without the tracking error, all the
    /// sensing kept. Gives up margin against the tracking error.
    PositionMargin,
    /// Step 2, the lost link: not even the link alone closes at `p_max` at the belief's
    /// median gain, so this slot's link is lost whatever is done. The slot senses all it can
    /// instead (every target up to its whole remaining requirement, else the largest fraction
    /// that fits), reports the outage and, where a target in its last slot is left short,
    /// lengthens the hover if it may.
    LinkLost,
    /// Step 2: the shares of targets that have later slots in the hover are scaled down, as
    /// little as fits beside the link at ε (by bisection): the rescaling of the next slots
    /// makes them up, so nothing is lost yet.
    Defer,
    /// Step 3's last slots: under fading the loop learns, with no more than
    /// `lost_link_repeats` slots of the hover's lengthening left and a target in its last
    /// share that `p_max` beside the link cannot serve, the slot gives the link up and senses
    /// all it can instead, as [`HoverRung::LinkLost`] (an outage slot whose data the buffer
    /// keeps, where the repeats left would otherwise end a target short).
    LastRepeatsSense,
    /// Step 3: in a hover's last slot (or, under fading the loop learns, in any slot holding
    /// a target's last share) the hover is lengthened by a slot: every share, the last ones
    /// too, is scaled down as little as fits beside the link at ε (or, where the link alone
    /// does not fit at ε and the loop learns the channel, at the least relaxed outage bound at
    /// which it does), and the repeated slot makes them up. Costs a slot of hover energy,
    /// loses nothing.
    Lengthen,
    /// Step 4: the link's design outage probability is relaxed (`relaxed_outages`, in order),
    /// the shares of targets in their last slot kept: a share cut there is a target short for
    /// good, an inspection to repeat, while an outage loses one slot's data.
    RelaxOutage,
    /// Step 4, last: even the most relaxed bound does not fit beside the last shares; the link
    /// takes the power they leave, the least design gain that fits (by bisection in log gain
    /// up to `link_gain_span` times the most relaxed bound's); its outage probability is then
    /// what that power gives, often near 1.
    LinkTakesRest,
    /// Step 5: the last shares alone exceed what `p_max` leaves the link even at the most
    /// relaxed bound: the slot is given to sensing as for a lost link (a target short is for
    /// good, while the link is lost in this slot but for a chance under 1%), and the hover
    /// lengthened for the rest if it may be.
    SenseForLastShares,
    /// Step 5, when not even the slot given to sensing fits: every share, the last ones too,
    /// is scaled (`last_resort_scales`, in order) beside the link at the most relaxed bound.
    ScaleEveryShare,
    /// Step 5, last: no sensing in this slot, the link alone at the most relaxed bound.
    SenseNothing,
    /// Step 6: the link alone takes exactly `p_max`, at whatever outage probability that
    /// gives (its power is inversely proportional to the design gain, so that gain follows
    /// from one solve).
    LinkAlone,
    /// Step 7, the floor: the slot's sensing as scheduled with the least position margin,
    /// the link at ε, and the least excess over `p_max` (reported as a power violation).
    LeastExcess,
}

impl HoverRung {
    /// The rungs tried in order; [`HoverRung::LeastExcess`] is the floor, taken when none of
    /// them serves the slot.
    pub const LADDER: [HoverRung; 13] = [
        HoverRung::SenseAhead,
        HoverRung::Robust,
        HoverRung::PositionMargin,
        HoverRung::LinkLost,
        HoverRung::Defer,
        HoverRung::LastRepeatsSense,
        HoverRung::Lengthen,
        HoverRung::RelaxOutage,
        HoverRung::LinkTakesRest,
        HoverRung::SenseForLastShares,
        HoverRung::ScaleEveryShare,
        HoverRung::SenseNothing,
        HoverRung::LinkAlone,
    ];

    /// The rung's name: `sense-ahead`, `robust`, ..., `least-excess`.
    pub fn name(self) -> &'static str {
        match self {
            HoverRung::SenseAhead => "sense-ahead",
            HoverRung::Robust => "robust",
            HoverRung::PositionMargin => "position-margin",
            HoverRung::LinkLost => "link-lost",
            HoverRung::Defer => "defer",
            HoverRung::LastRepeatsSense => "last-repeats-sense",
            HoverRung::Lengthen => "lengthen",
            HoverRung::RelaxOutage => "relax-outage",
            HoverRung::LinkTakesRest => "link-takes-rest",
            HoverRung::SenseForLastShares => "sense-for-last-shares",
            HoverRung::ScaleEveryShare => "scale-every-share",
            HoverRung::SenseNothing => "sense-nothing",
            HoverRung::LinkAlone => "link-alone",
            HoverRung::LeastExcess => "least-excess",
        }
    }

    /// The step of the rule (in the module documentation of [`crate::mpc`]) the rung belongs
    /// to, 0 to 7.
    pub fn step(self) -> usize {
        match self {
            HoverRung::SenseAhead => 0,
            HoverRung::Robust | HoverRung::PositionMargin => 1,
            HoverRung::LinkLost | HoverRung::Defer => 2,
            HoverRung::Lengthen | HoverRung::LastRepeatsSense => 3,
            HoverRung::RelaxOutage | HoverRung::LinkTakesRest => 4,
            HoverRung::SenseForLastShares
            | HoverRung::ScaleEveryShare
            | HoverRung::SenseNothing => 5,
            HoverRung::LinkAlone => 6,
            HoverRung::LeastExcess => 7,
        }
    }
}

/// A hover slot's sensing: its scheduled targets, whether this is a target's last planned slot
/// of the hover, and each target's whole remaining requirement (linear SNR, with the margin).
pub(super) struct Shares {
    pub(super) now: Vec<ScheduledTarget>,
    pub(super) last: Vec<bool>,
    pub(super) rest: Vec<f64>,
}

/// A hover slot to design beams for: where the vehicles are, what it senses, what is known of
/// the link, and what the replanner allows it.
pub(super) struct HoverSlot<'a> {
    /// The scenario's parameters.
    pub(super) params: &'a Params,
    /// The replanner's tuned numbers.
    pub(super) tuning: &'a ReplannerOptions,
    /// Whether the scenario's `[truth]` has fading ([`HoverRung::SenseAhead`] only then).
    pub(super) fading: bool,
    /// Whether the loop learns each slot's channel (channel state `delayed` or `estimated`).
    pub(super) learns_channel: bool,
    /// Whether the hover may be lengthened by this slot as its last ([`super::Mpc::may_extend`]).
    pub(super) may_extend: bool,
    /// Whether this slot, holding a target's last share, may be flown again
    /// ([`super::Mpc::may_repeat`]).
    pub(super) may_repeat: bool,
    /// The slots the hover may still be lengthened by ([`super::Mpc::repeats_left`]).
    pub(super) repeats_left: usize,
    /// The UAV (at its hover point and altitude).
    pub(super) uav: Vector3<f64>,
    /// The USV's predicted position at the end of the slot.
    pub(super) usv: Vector2<f64>,
    /// The slot's sensing.
    pub(super) shares: &'a Shares,
    /// What is known of the slot's fading.
    pub(super) link: &'a LinkBelief,
    /// The design outage probability ε.
    pub(super) eps: f64,
}

/// Beams and how the link was designed.
pub(super) type Served = (SlotBeams, LinkDesign);

/// The shares at a fraction and their beams.
type Fit = (Vec<ScheduledTarget>, SlotBeams);

/// The ladder over one slot: the slot and what its rungs share.
pub(super) struct Ladder<'a> {
    slot: &'a HoverSlot<'a>,
    /// The belief's ε-quantile, the gain the link is designed for.
    x: f64,
    /// The design at `x` with nothing traded.
    full: LinkDesign,
    /// The full position margin (dB), `link_margin_db`.
    m0: f64,
    /// The least position margin (dB) the later rungs design with.
    m_low: f64,
    /// The slot's scheduled sensing SINR in all.
    requested: f64,
    /// The belief's median gain, when asked for.
    median: OnceCell<f64>,
    /// The most relaxed bound `(x_e, e)` of `relaxed_outages` (`(x, ε)` without one), when
    /// asked for.
    most_relaxed: OnceCell<(f64, f64)>,
}

/// The bounds of `relaxed` (the options' `relaxed_outages`) above `eps` with the design gains
/// `link` gives them, each gain above the last kept (from `x`, `eps`'s own): a bound whose
/// quantile is no higher designs the same slot again (the law's quantiles saturate when it has
/// no spread). [`HoverRung::Lengthen`] and [`HoverRung::RelaxOutage`] try them in this order;
/// computed as they are tried.
fn relaxed_bounds<'a>(
    link: &'a LinkBelief,
    relaxed: &'a [f64],
    eps: f64,
    x: f64,
) -> impl Iterator<Item = (f64, f64)> + 'a {
    let mut last = x;
    relaxed
        .iter()
        .copied()
        .filter(move |&e| e > eps)
        .filter_map(move |e| {
            let xe = link.gain_quantile(e);
            (xe > last).then(|| {
                last = xe;
                (e, xe)
            })
        })
}

impl<'a> Ladder<'a> {
    /// The ladder over `slot`.
    pub(super) fn new(slot: &'a HoverSlot<'a>) -> Ladder<'a> {
        let x = slot.link.gain_quantile(slot.eps);
        let m0 = slot.tuning.link_margin_db;
        Ladder {
            slot,
            x,
            full: LinkDesign::bounded(slot.link, x, slot.eps),
            m0,
            m_low: slot.tuning.least_margin_db.min(m0),
            requested: slot.shares.now.iter().map(|t| t.sinr).sum(),
            median: OnceCell::new(),
            most_relaxed: OnceCell::new(),
        }
    }

    /// The slot's beams: the first rung of [`HoverRung::LADDER`] that serves it, else the
    /// floor, with the rung that did.
    pub(super) fn design(&self) -> Result<(SlotBeams, LinkDesign, HoverRung), SolveError> {
        self.design_with(&HoverRung::LADDER)
    }

    /// The first of `rungs`, in their order, that serves the slot, else
    /// [`HoverRung::LeastExcess`].
    fn design_with(
        &self,
        rungs: &[HoverRung],
    ) -> Result<(SlotBeams, LinkDesign, HoverRung), SolveError> {
        for &rung in rungs {
            if let Some((beams, design)) = self.rung(rung) {
                return Ok((beams, design, rung));
            }
        }
        self.least_excess()
            .map(|(beams, design)| (beams, design, HoverRung::LeastExcess))
    }

    /// What `rung` designs for the slot, if it serves it.
    fn rung(&self, rung: HoverRung) -> Option<Served> {
        match rung {
            HoverRung::SenseAhead => self.sense_ahead(),
            HoverRung::Robust => self.robust(),
            HoverRung::PositionMargin => self.position_margin(),
            HoverRung::LinkLost => self.link_lost(),
            HoverRung::Defer => self.defer(),
            HoverRung::LastRepeatsSense => self.last_repeats_sense(),
            HoverRung::Lengthen => self.lengthen(),
            HoverRung::RelaxOutage => self.relax_outage(),
            HoverRung::LinkTakesRest => self.link_takes_rest(),
            HoverRung::SenseForLastShares => self.sense_for_last_shares(),
            HoverRung::ScaleEveryShare => self.scale_every_share(),
            HoverRung::SenseNothing => self.sense_nothing(),
            HoverRung::LinkAlone => self.link_alone(),
            HoverRung::LeastExcess => self.least_excess().ok(),
        }
    }

    /// P6 for `targets` with `params` within `p_max`.
    fn fit(&self, params: &Params, targets: &[ScheduledTarget]) -> Option<SlotBeams> {
        let s = self.slot;
        solve_slot(params, &s.uav, &s.usv, targets, Budget::Hard).ok()
    }

    /// P6 for `targets` with `params`, over `p_max` at a penalty.
    fn soft(&self, params: &Params, targets: &[ScheduledTarget]) -> Result<SlotBeams, SolveError> {
        let s = self.slot;
        let budget = Budget::Soft {
            penalty: EXCESS_PENALTY,
        };
        solve_slot(params, &s.uav, &s.usv, targets, budget)
    }

    /// Parameters with the position margin `margin_db` and the design gain `x`.
    fn designed(&self, margin_db: f64, x: f64) -> Params {
        designed(self.slot.params, margin_db, x)
    }

    /// Whether a target is in its last planned slot of the hover.
    fn any_last(&self) -> bool {
        self.slot.shares.last.iter().any(|&l| l)
    }

    /// The belief's median gain.
    fn median(&self) -> f64 {
        *self
            .median
            .get_or_init(|| self.slot.link.gain_quantile(0.5))
    }

    /// The most relaxed bound's gain and outage probability (`(x, ε)` when none is above ε).
    fn most_relaxed(&self) -> (f64, f64) {
        *self.most_relaxed.get_or_init(|| {
            let s = self.slot;
            relaxed_bounds(s.link, &s.tuning.relaxed_outages, s.eps, self.x)
                .last()
                .map_or((self.x, s.eps), |(e, xe)| (xe, e))
        })
    }

    /// The slot's sensing with target k's share scaled by `f(k is in its last slot)`.
    fn scaled(&self, f: &dyn Fn(bool) -> f64) -> Vec<ScheduledTarget> {
        let sh = self.slot.shares;
        sh.now
            .iter()
            .zip(&sh.last)
            .map(|(t, &is_last)| ScheduledTarget {
                sinr: t.sinr * f(is_last),
                ..*t
            })
            .filter(|t| t.sinr > 0.0)
            .collect()
    }

    /// The design of a traded slot: beams for the gain `x`, the `e`-quantile when known, with
    /// the fraction of the slot's sensing that `less` keeps.
    fn traded(&self, beams: SlotBeams, less: &[ScheduledTarget], x: f64, e: Option<f64>) -> Served {
        let link = self.slot.link;
        let kept: f64 = less.iter().map(|t| t.sinr).sum();
        let mut d = match e {
            Some(e) => LinkDesign::bounded(link, x, e),
            None => LinkDesign::at(link, x),
        };
        d.sensing_kept = if self.requested > 0.0 {
            kept / self.requested
        } else {
            1.0
        };
        d.power_bound = true;
        (beams, d)
    }

    /// The shares `share(f)` of the largest fraction `f` (to `2^-share_bisections`) that fits
    /// beside the link of `params`, and their beams, when the shares at `f = 0` fit; by
    /// bisection.
    fn largest(&self, share: &dyn Fn(f64) -> Vec<ScheduledTarget>, params: &Params) -> Option<Fit> {
        let fit = |f: f64| {
            let less = share(f);
            self.fit(params, &less).map(|b| (less, b))
        };
        let mut best = fit(0.0)?;
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        for _ in 0..self.slot.tuning.share_bisections {
            let mid = 0.5 * (lo + hi);
            match fit(mid) {
                Some(found) => (lo, best) = (mid, found),
                None => hi = mid,
            }
        }
        Some(best)
    }

    /// The slot given up by the link ([`HoverRung::LinkLost`], [`HoverRung::SenseForLastShares`]):
    /// it senses all it can instead (every target up to its whole remaining requirement; the
    /// link's constraint at `lost_link_gain` times the nominal gain costs nothing), and where a
    /// target in its last slot is left short, the hover is lengthened if it may be.
    fn sense_instead(&self) -> Option<Served> {
        let sh = self.slot.shares;
        let ahead = |f: f64| -> Vec<ScheduledTarget> {
            sh.now
                .iter()
                .zip(&sh.rest)
                .map(|(t, &rest)| ScheduledTarget {
                    sinr: f * rest.max(t.sinr),
                    ..*t
                })
                .filter(|t| t.sinr > 0.0)
                .collect()
        };
        let free = self.designed(self.m_low, self.slot.tuning.lost_link_gain);
        let whole = ahead(1.0);
        let (most, beams, short) = match self.fit(&free, &whole) {
            Some(b) => (whole, b, false),
            None => {
                let (most, b) = self.largest(&ahead, &free)?;
                (most, b, true)
            }
        };
        let (beams, mut d) = self.traded(beams, &most, self.median(), None);
        d.outage = 1.0;
        d.link_lost = true;
        d.extends_hover = short && self.any_last() && self.slot.may_extend;
        Some((beams, d))
    }

    /// [`HoverRung::SenseAhead`].
    fn sense_ahead(&self) -> Option<Served> {
        let s = self.slot;
        let sh = s.shares;
        if !(s.fading && sh.last.iter().any(|&l| !l)) {
            return None;
        }
        let pm = self.designed(self.m0, self.x);
        for &f in &s.tuning.sense_ahead {
            let ahead: Vec<ScheduledTarget> = sh
                .now
                .iter()
                .zip(&sh.last)
                .zip(&sh.rest)
                .map(|((t, &is_last), &rest)| ScheduledTarget {
                    sinr: if is_last {
                        t.sinr
                    } else {
                        t.sinr + f * (rest - t.sinr).max(0.0)
                    },
                    ..*t
                })
                .collect();
            if let Some(b) = self.fit(&pm, &ahead) {
                return Some((b, self.full));
            }
        }
        None
    }

    /// [`HoverRung::Robust`].
    fn robust(&self) -> Option<Served> {
        let s = self.slot;
        let q = Vector2::new(s.uav.x, s.uav.y);
        let radial = (s.usv - q)
            .try_normalize(1e-9)
            .unwrap_or(Vector2::new(1.0, 0.0));
        let tol = s.tuning.usv_tolerance;
        let also = [s.usv + radial * tol, s.usv - radial * tol];
        let pm = self.designed(self.m0, self.x);
        solve_slot_robust(&pm, &s.uav, &s.usv, &also, &s.shares.now, Budget::Hard)
            .ok()
            .map(|b| (b, self.full))
    }

    /// [`HoverRung::PositionMargin`].
    fn position_margin(&self) -> Option<Served> {
        let s = self.slot;
        s.tuning.position_margins_db.iter().find_map(|&margin| {
            let pmm = self.designed(margin.min(self.m0), self.x);
            self.fit(&pmm, &s.shares.now).map(|b| (b, self.full))
        })
    }

    /// [`HoverRung::LinkLost`].
    fn link_lost(&self) -> Option<Served> {
        let alone = self.fit(&self.designed(self.m_low, self.median()), &[]);
        if alone.is_some() {
            return None;
        }
        self.sense_instead()
    }

    /// [`HoverRung::LastRepeatsSense`].
    fn last_repeats_sense(&self) -> Option<Served> {
        let s = self.slot;
        if !(s.fading
            && s.learns_channel
            && s.repeats_left <= s.tuning.lost_link_repeats
            && self.any_last())
        {
            return None;
        }
        self.sense_instead()
    }

    /// [`HoverRung::Defer`].
    fn defer(&self) -> Option<Served> {
        let defer = |f: f64| self.scaled(&|is_last| if is_last { 1.0 } else { f });
        let pmm = self.designed(self.m_low, self.x);
        self.largest(&defer, &pmm)
            .map(|(less, b)| self.traded(b, &less, self.x, Some(self.slot.eps)))
    }

    /// [`HoverRung::Lengthen`].
    fn lengthen(&self) -> Option<Served> {
        let s = self.slot;
        if !(self.any_last() && s.may_repeat) {
            return None;
        }
        let all = |f: f64| self.scaled(&|_| f);
        let lengthened = |e: f64, xe: f64, params: &Params| {
            self.largest(&all, params).map(|(less, b)| {
                let (b, mut d) = self.traded(b, &less, xe, Some(e));
                d.extends_hover = true;
                (b, d)
            })
        };
        if let Some(found) = lengthened(s.eps, self.x, &self.designed(self.m_low, self.x)) {
            return Some(found);
        }
        // Relaxed bounds only where the loop learns the channel (see `Mpc::learns_channel`).
        if !s.learns_channel {
            return None;
        }
        relaxed_bounds(s.link, &s.tuning.relaxed_outages, s.eps, self.x)
            .find_map(|(e, xe)| lengthened(e, xe, &self.designed(self.m_low, xe)))
    }

    /// The shares of the targets in their last slot, the others' dropped.
    fn last_only(&self) -> Vec<ScheduledTarget> {
        self.scaled(&|is_last| if is_last { 1.0 } else { 0.0 })
    }

    /// [`HoverRung::RelaxOutage`].
    fn relax_outage(&self) -> Option<Served> {
        let s = self.slot;
        let last_only = self.last_only();
        relaxed_bounds(s.link, &s.tuning.relaxed_outages, s.eps, self.x).find_map(|(e, xe)| {
            self.fit(&self.designed(self.m_low, xe), &last_only)
                .map(|b| self.traded(b, &last_only, xe, Some(e)))
        })
    }

    /// [`HoverRung::LinkTakesRest`]: the least design gain that fits (the most link power),
    /// by bisection in log gain between the most relaxed bound's, which does not fit, and
    /// `link_gain_span` times it.
    fn link_takes_rest(&self) -> Option<Served> {
        let t = self.slot.tuning;
        let last_only = self.last_only();
        let fits = |g: f64| self.fit(&self.designed(self.m_low, g), &last_only);
        let relaxed = self.most_relaxed().0;
        let (mut lo, mut hi) = (relaxed, relaxed * t.link_gain_span);
        let mut best = fits(hi)?;
        for _ in 0..t.link_gain_bisections {
            let mid = (lo * hi).sqrt();
            match fits(mid) {
                Some(b) => (hi, best) = (mid, b),
                None => lo = mid,
            }
        }
        Some(self.traded(best, &last_only, hi, None))
    }

    /// [`HoverRung::SenseForLastShares`].
    fn sense_for_last_shares(&self) -> Option<Served> {
        if !self.any_last() {
            return None;
        }
        self.sense_instead()
    }

    /// [`HoverRung::ScaleEveryShare`].
    fn scale_every_share(&self) -> Option<Served> {
        let (relaxed, relaxed_eps) = self.most_relaxed();
        let pe = self.designed(self.m_low, relaxed);
        self.slot
            .tuning
            .last_resort_scales
            .iter()
            .find_map(|&scale| {
                let less = self.scaled(&|_| scale);
                self.fit(&pe, &less)
                    .map(|b| self.traded(b, &less, relaxed, Some(relaxed_eps)))
            })
    }

    /// [`HoverRung::SenseNothing`].
    fn sense_nothing(&self) -> Option<Served> {
        let (relaxed, relaxed_eps) = self.most_relaxed();
        let pe = self.designed(self.m_low, relaxed);
        self.fit(&pe, &[])
            .map(|b| self.traded(b, &[], relaxed, Some(relaxed_eps)))
    }

    /// [`HoverRung::LinkAlone`]: the gain that takes exactly `p_max` is the most relaxed
    /// bound's times the power the link needs there over `p_max`.
    fn link_alone(&self) -> Option<Served> {
        let p_max = self.slot.params.p_max;
        let relaxed = self.most_relaxed().0;
        let b = self.soft(&self.designed(self.m_low, relaxed), &[]).ok()?;
        if b.power <= 0.0 {
            return None;
        }
        let fit = relaxed * b.power / p_max;
        let b = self.soft(&self.designed(self.m_low, fit), &[]).ok()?;
        (b.power <= p_max * (1.0 + 1e-6)).then(|| self.traded(b, &[], fit, None))
    }

    /// [`HoverRung::LeastExcess`].
    fn least_excess(&self) -> Result<Served, SolveError> {
        let pm = self.designed(self.m_low, self.x);
        self.soft(&pm, &self.slot.shares.now).map(|b| {
            (
                b,
                LinkDesign {
                    power_bound: true,
                    ..self.full
                },
            )
        })
    }
}

#[cfg(test)]
mod tests {
    //! Each rung on a slot built by hand to need it: the UAV hovers 100 m above the origin with
    //! `paper-default`'s radio (the link alone takes 8.3 W of the 20 W `p_max` with the USV 60 m
    //! aside, 22 W at 110 m, about 48 W at 150 m), one target straight below it (about 1.2 W per
    //! unit of sensing SINR). Each test checks that the ladder's first rung to serve the slot
    //! is the one under test, what that rung gave up, and which rung serves it without that one.

    use super::*;
    use crate::stage::beams::target_channel;
    use models::array::inner;
    use models::fading::RicianFading;
    use num_complex::Complex64;

    /// A hover slot under construction.
    struct Case {
        params: Params,
        tuning: ReplannerOptions,
        fading: bool,
        learns_channel: bool,
        may_extend: bool,
        may_repeat: bool,
        repeats_left: usize,
        usv: Vector2<f64>,
        shares: Shares,
        link: LinkBelief,
    }

    impl Case {
        /// The USV `r` metres aside, no sensing, no fading, a slot that may not be repeated.
        fn usv_at(r: f64) -> Case {
            Case {
                params: scenarios::builtin("paper-default").unwrap().scenario.params,
                tuning: ReplannerOptions::default(),
                fading: false,
                learns_channel: true,
                may_extend: false,
                may_repeat: false,
                repeats_left: 14,
                usv: Vector2::new(r, 0.0),
                shares: Shares {
                    now: Vec::new(),
                    last: Vec::new(),
                    rest: Vec::new(),
                },
                link: LinkBelief::unit(),
            }
        }

        /// The target below the UAV with this slot's SINR share, whether this is its last
        /// planned slot, and its whole remaining requirement.
        fn target(mut self, sinr: f64, last: bool, rest: f64) -> Case {
            self.shares = Shares {
                now: vec![ScheduledTarget {
                    index: 0,
                    position: Vector2::zeros(),
                    sinr,
                }],
                last: vec![last],
                rest: vec![rest],
            };
            self
        }

        /// The scenario's fading, the replanner knowing only its Rician law (K = 15 dB).
        fn rician(mut self) -> Case {
            self.fading = true;
            self.link = RicianFading {
                k_db: 15.0,
                correlation: 0.9,
            }
            .prior();
            self
        }

        fn slot(&self) -> HoverSlot<'_> {
            HoverSlot {
                params: &self.params,
                tuning: &self.tuning,
                fading: self.fading,
                learns_channel: self.learns_channel,
                may_extend: self.may_extend,
                may_repeat: self.may_repeat,
                repeats_left: self.repeats_left,
                uav: Vector3::new(0.0, 0.0, self.params.altitude),
                usv: self.usv,
                shares: &self.shares,
                link: &self.link,
                eps: 1e-4,
            }
        }

        /// The slot's design, checked to come from `rung`, and from `then` without it.
        fn served_by(&self, rung: HoverRung, then: HoverRung) -> Served {
            let slot = self.slot();
            let ladder = Ladder::new(&slot);
            let (beams, design, by) = ladder.design().unwrap();
            assert_eq!(by, rung, "{design:?}");
            let without: Vec<HoverRung> = HoverRung::LADDER
                .into_iter()
                .filter(|&r| r != rung)
                .collect();
            let (_, _, other) = ladder.design_with(&without).unwrap();
            assert_eq!(other, then, "without {}", rung.name());
            assert!(
                beams.power <= self.params.p_max * (1.0 + 1e-6) || rung == HoverRung::LeastExcess
            );
            (beams, design)
        }

        /// The target's sensing SINR under `beams` (alone in the slot: no other sensing beam).
        fn sensed(&self, beams: &SlotBeams) -> f64 {
            let uav = Vector3::new(0.0, 0.0, self.params.altitude);
            let g = target_channel(&self.params, &uav, &Vector2::zeros());
            beams.v.iter().map(|(_, v)| inner(&g, v).norm_sqr()).sum()
        }
    }

    /// The largest `s` in `[lo, hi]` with `fits(s)`, by bisection (`fits(lo)` holds).
    fn edge(fits: impl Fn(f64) -> bool, mut lo: f64, mut hi: f64) -> f64 {
        assert!(fits(lo) && !fits(hi));
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if fits(mid) { lo = mid } else { hi = mid }
        }
        lo
    }

    #[test]
    fn the_ladder_names_each_rung_once_in_the_rule_s_order() {
        let names: std::collections::BTreeSet<&str> =
            HoverRung::LADDER.iter().map(|r| r.name()).collect();
        assert_eq!(names.len(), HoverRung::LADDER.len());
        assert!(!HoverRung::LADDER.contains(&HoverRung::LeastExcess));
        let steps: Vec<usize> = HoverRung::LADDER.iter().map(|r| r.step()).collect();
        assert!(steps.windows(2).all(|w| w[0] <= w[1]), "{steps:?}");
        assert_eq!(HoverRung::LeastExcess.step(), 7);
    }

    #[test]
    fn sense_ahead_takes_more_than_the_share_when_the_channel_is_good() {
        // Under fading, a known good channel: a share of 1 with 10 to go. All of it (20.4 W with
        // the link) does not fit, three quarters of the way (1 + 0.75 * 9) does.
        let mut case = Case::usv_at(60.0).target(1.0, false, 10.0);
        case.fading = true;
        case.link = LinkBelief::known(Complex64::new(1.0, 0.0));
        let (beams, design) = case.served_by(HoverRung::SenseAhead, HoverRung::Robust);
        let sensed = case.sensed(&beams);
        assert!((sensed - 7.75).abs() < 1e-6 * 7.75, "{sensed}");
        assert_eq!(design.sensing_kept, 1.0);
        assert!(!design.power_bound);
    }

    #[test]
    fn robust_serves_a_slot_that_trades_nothing() {
        // A share of 1 robust to the USV 1.5 m nearer or farther: 14.2 W (10.5 W without).
        let case = Case::usv_at(60.0).target(1.0, false, 10.0);
        let (beams, design) = case.served_by(HoverRung::Robust, HoverRung::PositionMargin);
        assert!(case.sensed(&beams) >= 1.0 - 1e-6);
        assert_eq!(design.outage, 0.0);
        assert!(!design.power_bound && design.sensing_kept == 1.0);
    }

    #[test]
    fn position_margin_keeps_the_sensing_when_the_robust_design_does_not_fit() {
        // Just beyond the largest share the robust design fits.
        let robust = |s: f64| {
            let case = Case::usv_at(60.0).target(s, false, 20.0);
            Ladder::new(&case.slot()).robust().is_some()
        };
        let s = edge(robust, 0.1, 20.0) * 1.01;
        let case = Case::usv_at(60.0).target(s, false, 20.0);
        let (beams, design) = case.served_by(HoverRung::PositionMargin, HoverRung::Defer);
        assert!(case.sensed(&beams) >= s * (1.0 - 1e-6));
        assert!(!design.power_bound && design.sensing_kept == 1.0);
    }

    #[test]
    fn a_lost_link_gives_the_slot_to_sensing() {
        // 150 m aside the link alone needs about 48 W: lost whatever is done. The slot senses
        // the target's whole remaining requirement instead.
        let case = Case::usv_at(150.0).target(3.0, false, 10.0);
        let (beams, design) = case.served_by(HoverRung::LinkLost, HoverRung::LinkTakesRest);
        assert!(design.link_lost && design.outage == 1.0);
        assert!(case.sensed(&beams) >= 10.0 * (1.0 - 1e-6));
        assert!(!design.extends_hover);
    }

    #[test]
    fn defer_scales_down_the_shares_later_slots_make_up() {
        // A share of 30 (about 44 W with the link) with later slots to make it up.
        let case = Case::usv_at(60.0).target(30.0, false, 40.0);
        let (beams, design) = case.served_by(HoverRung::Defer, HoverRung::LinkTakesRest);
        assert!(design.power_bound && design.outage == 0.0);
        assert!(0.0 < design.sensing_kept && design.sensing_kept < 1.0);
        // The largest fraction that fits, to 1/64.
        let sensed = case.sensed(&beams);
        assert!((sensed - 30.0 * design.sensing_kept).abs() < 1e-6 * sensed);
        let more =
            Case::usv_at(60.0).target(30.0 * (design.sensing_kept + 1.0 / 64.0), false, 40.0);
        assert!(Ladder::new(&more.slot()).position_margin().is_none());
    }

    #[test]
    fn lengthen_repeats_a_last_slot_rather_than_cut_its_share() {
        // The same share, but the target's last: the hover is lengthened by a slot.
        let mut case = Case::usv_at(60.0).target(30.0, true, 30.0);
        case.may_repeat = true;
        let (_, design) = case.served_by(HoverRung::Lengthen, HoverRung::SenseForLastShares);
        assert!(design.extends_hover && !design.link_lost);
        assert!(0.0 < design.sensing_kept && design.sensing_kept < 1.0);
        assert_eq!(design.outage, 0.0);
    }

    #[test]
    fn lengthen_relaxes_the_link_only_where_the_loop_learns_the_channel() {
        // Under the Rician law the link 40 m aside (6.0 W at the nominal gain) does not fit
        // at the law's 1e-4-quantile (5.5 dB down) but does at its 1e-3-quantile.
        let mut case = Case::usv_at(40.0).rician().target(2.0, true, 2.0);
        case.may_repeat = true;
        let (_, design) = case.served_by(HoverRung::Lengthen, HoverRung::RelaxOutage);
        assert!(design.extends_hover);
        assert!((design.outage - 1e-3).abs() < 1e-12, "{design:?}");
        case.learns_channel = false;
        let slot = case.slot();
        assert!(Ladder::new(&slot).lengthen().is_none());
    }

    #[test]
    fn the_last_repeats_give_the_link_up_for_a_short_target() {
        // A last share of 10 (20.4 W with the link, 12 W alone) under fading the loop learns
        // (a known channel at the nominal gain), with only `lost_link_repeats` slots of the
        // hover's lengthening left: the slot senses all of it with the link lost, where
        // Lengthen would cut it to fit beside the link.
        let mut case = Case::usv_at(60.0).target(10.0, true, 10.0);
        case.fading = true;
        case.link = LinkBelief::known(Complex64::new(1.0, 0.0));
        case.may_repeat = true;
        case.may_extend = true;
        case.repeats_left = case.tuning.lost_link_repeats;
        let (beams, design) = case.served_by(HoverRung::LastRepeatsSense, HoverRung::Lengthen);
        assert!(design.link_lost && design.outage == 1.0);
        assert!(case.sensed(&beams) >= 10.0 * (1.0 - 1e-6));
        assert!(!design.extends_hover);
        let slot = case.slot();
        let (kept, _) = Ladder::new(&slot).lengthen().unwrap();
        assert!(case.sensed(&kept) < 10.0 * (1.0 - 1e-3));
        // With more repeats left, or for a share later slots make up, the link is kept.
        case.repeats_left += 1;
        assert!(Ladder::new(&case.slot()).last_repeats_sense().is_none());
        let mut later = Case::usv_at(60.0).target(10.0, false, 20.0);
        later.fading = true;
        later.repeats_left = 0;
        assert!(Ladder::new(&later.slot()).last_repeats_sense().is_none());
    }

    #[test]
    fn relax_outage_designs_the_link_for_a_likelier_fade() {
        // The same link, sensing that later slots make up: the link at 1e-3, no sensing.
        let case = Case::usv_at(40.0).rician().target(2.0, false, 4.0);
        let (beams, design) = case.served_by(HoverRung::RelaxOutage, HoverRung::LinkTakesRest);
        assert!((design.outage - 1e-3).abs() < 1e-12, "{design:?}");
        assert!(beams.v.is_empty() && design.sensing_kept == 0.0);
    }

    #[test]
    fn the_link_takes_what_the_last_shares_leave() {
        // A last share of 10 (20.4 W with the link at the nominal gain), no relaxed bound
        // without fading: the link is designed for the least gain that fits beside it.
        let case = Case::usv_at(60.0).target(10.0, true, 10.0);
        let (beams, design) =
            case.served_by(HoverRung::LinkTakesRest, HoverRung::SenseForLastShares);
        assert!(design.design_gain > 1.0 && design.outage == 1.0);
        assert_eq!(design.sensing_kept, 1.0);
        assert!(case.sensed(&beams) >= 10.0 * (1.0 - 1e-6));
        assert!(beams.power > case.params.p_max * 0.999, "{}", beams.power);
    }

    #[test]
    fn last_shares_that_do_not_fit_even_beside_a_free_link_take_the_slot() {
        // A last share of 30 takes about 36 W alone: the slot is given to sensing, its largest
        // fraction, and the link lost in it.
        let case = Case::usv_at(60.0).target(30.0, true, 30.0);
        let (beams, design) =
            case.served_by(HoverRung::SenseForLastShares, HoverRung::SenseNothing);
        assert!(design.link_lost && !design.extends_hover);
        assert!(0.0 < design.sensing_kept && design.sensing_kept < 1.0);
        assert!(case.sensed(&beams) > 10.0);
    }

    /// A slot 110 m aside under the Rician law (the link alone 22 W at the nominal gain: lost
    /// at the median, not at the 0.99-quantile) whose last share is `times` the largest that
    /// fits beside the link at the most relaxed bound. With the link's gain in a lost slot and
    /// the span of step 4's bisection both 1 (the nominal gain, the most relaxed bound's), the
    /// slot given to sensing does not fit and the last-resort rungs are reached.
    fn beyond_the_last_resort(times: f64) -> Case {
        let build = |s: f64| {
            let mut case = Case::usv_at(110.0).rician().target(s, true, s);
            case.tuning.lost_link_gain = 1.0;
            case.tuning.link_gain_span = 1.0;
            case
        };
        let fits = |s: f64| {
            let case = build(s);
            let slot = case.slot();
            let ladder = Ladder::new(&slot);
            let relaxed = ladder.most_relaxed().0;
            let pe = ladder.designed(ladder.m_low, relaxed);
            ladder.fit(&pe, &slot.shares.now).is_some()
        };
        build(edge(fits, 1e-3, 20.0) * times)
    }

    #[test]
    fn every_share_is_scaled_when_not_even_the_slot_given_to_sensing_fits() {
        let case = beyond_the_last_resort(1.1);
        let (_, design) = case.served_by(HoverRung::ScaleEveryShare, HoverRung::SenseNothing);
        assert!((design.sensing_kept - 0.8).abs() < 1e-12, "{design:?}");
        assert!((design.outage - 0.99).abs() < 1e-12);
    }

    #[test]
    fn the_slot_senses_nothing_when_no_scale_fits() {
        let case = beyond_the_last_resort(3.0);
        let (beams, design) = case.served_by(HoverRung::SenseNothing, HoverRung::LinkAlone);
        assert!(beams.v.is_empty() && design.sensing_kept == 0.0);
        assert!((design.outage - 0.99).abs() < 1e-12);
    }

    #[test]
    fn the_link_alone_takes_p_max_beyond_even_a_free_link_s_reach() {
        // 10 km aside not even the lost slot's free link (10⁶ times the nominal gain) closes.
        let case = Case::usv_at(10_000.0).target(3.0, true, 3.0);
        let (beams, design) = case.served_by(HoverRung::LinkAlone, HoverRung::LeastExcess);
        assert!(beams.v.is_empty());
        assert!((beams.power - case.params.p_max).abs() < 1e-6 * case.params.p_max);
        assert!(design.outage == 1.0 && design.power_bound);
    }

    #[test]
    fn the_floor_keeps_the_sensing_over_the_budget() {
        // With no rung left, a slot over budget gets its sensing at the least excess.
        let case = Case::usv_at(60.0).target(30.0, true, 30.0);
        let slot = case.slot();
        let (beams, design, rung) = Ladder::new(&slot).design_with(&[]).unwrap();
        assert_eq!(rung, HoverRung::LeastExcess);
        assert!(beams.excess > 0.0 && design.power_bound);
        assert!(case.sensed(&beams) >= 30.0 * (1.0 - 1e-6));
    }
}
