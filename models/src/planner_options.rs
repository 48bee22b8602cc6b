//! [`PlannerOptions`]: every tuned number of the planner's search over hover plans, of the
//! mission's ranking of its candidates, and of the in-loop replanner, as data.
//!
//! The defaults are the planner the benchmarks, the tests and `docs/results.md` measure; the
//! numbers and why they are what they are (with the measurements that chose them) are in the
//! documentation of the code that reads them (`planner::hover::search`, `planner::mission`,
//! `planner::mpc`), in `docs/planner.md` and in `CHANGELOG.md`. A scenario file sets them in
//! its `[planner.search]`, `[planner.mission]` and `[planner.replanner]` tables; the struct lives
//! here, with the scenario that carries it, and the planner re-exports it as
//! `planner::PlannerOptions`.
//!
//! Every field has a range ([`PlannerOptions::validate`]): the ranges keep the search finite and
//! its fractions fractions, not the planner good; a value inside one may plan dearer (or not at
//! all) where the default plans.

use serde::{Deserialize, Serialize};

/// The tuned numbers of the planner, by the part of it that reads them. `Default` is today's
/// planner exactly.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerOptions {
    /// The search over hover plans (`planner::hover::search`, Section III).
    pub search: SearchOptions,
    /// The ranking, skipping and lengthening of the candidates' stages (`planner::mission`).
    pub mission: MissionOptions,
    /// The in-loop replanner (`planner::mpc`).
    pub replanner: ReplannerOptions,
}

/// The search over hover plans (the steps of `planner::hover::search`'s documentation): how
/// much of the family of clusterings it screens, probes and refines. Wider margins and larger
/// counts search more for more planning time; they never make a candidate the search refines
/// dearer, but the mission's plan can change either way.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SearchOptions {
    /// Radius (m) around each target within which the one-per-target "near" structures keep
    /// their hover points: wider shortens the flight, narrower keeps P6 as cheap as straight
    /// above.
    pub near_above: f64,
    /// Fraction above the least P3 start within which a clustering's start gets a P6 probe
    /// (step 2): wider probes more starts.
    pub start_margin: f64,
    /// Clusterings of least rough energy given a P3 start (step 2): more screens more of the
    /// family.
    pub pre_screened: usize,
    /// Fraction above the least screen within which clusterings are refined by P3 (step 3).
    pub screen_margin: f64,
    /// Most clusterings of several targets per point refined by each screen (step 3), and most
    /// competing clusterings refined free (step 4).
    pub max_refined: usize,
    /// Stand-off caps (m): every structure is refined again with its stand-off radii capped at
    /// each one that binds; the tightest also screens (steps 2 and 3). Empty: no caps.
    pub standoff_caps: Vec<f64>,
    /// Fraction above the least complete figure within which a held clustering competes and
    /// step 4 refines free structures with single targets sensed aside.
    pub free_margin: f64,
    /// Redrawn neighbours of each competing clustering refined free (step 4).
    pub redrawn: usize,
    /// Clusterings whose probe failed at the start refined at least (step 3), however many
    /// probed ones pass.
    pub unprobed_refined: usize,
    /// Fraction above the least complete figure within which a held clustering makes step 4
    /// refine the clusterings of every smaller Z too.
    pub tighter_margin: f64,
    /// Fraction above the least complete figure within which a candidate whose P6 probe adds
    /// slots is refined by P3 again with P6's hover lengths (step 5).
    pub again_margin: f64,
}

impl Default for SearchOptions {
    fn default() -> Self {
        Self {
            near_above: 15.0,
            start_margin: 0.15,
            pre_screened: 40,
            screen_margin: 0.04,
            max_refined: 3,
            standoff_caps: vec![100.0],
            free_margin: 0.03,
            redrawn: 2,
            unprobed_refined: 2,
            tighter_margin: 0.06,
            again_margin: 0.03,
        }
    }
}

/// The mission's ranking of the refined candidates and the stages' last resort
/// (`planner::mission`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MissionOptions {
    /// Fraction above a cheaper complete plan (and its figure) beyond which a candidate's
    /// stages are not planned: larger plans more candidates, for more time (the figure is an
    /// estimate, not a bound).
    pub skip_above: f64,
    /// Most slots a hover may be lengthened by when P5 stays over budget (tried 1, 2, 4, ...):
    /// larger recovers more hovers, at up to that many slots of hover energy each.
    pub max_extra_hover_slots: usize,
}

impl Default for MissionOptions {
    fn default() -> Self {
        Self {
            skip_above: 0.03,
            max_extra_hover_slots: 128,
        }
    }
}

/// The in-loop replanner's tuned numbers (`planner::mpc`; the steps are those of its
/// documentation's rule for a slot whose `p_max` cannot cover the link at ε with all of its
/// sensing).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReplannerOptions {
    /// SCA iterations of an in-loop P4 re-solve: more follows the plan's optimum more closely,
    /// for more time per flying slot.
    pub iterations: usize,
    /// Slots a flying re-solve looks ahead (to the offline plan's positions there): longer
    /// recovers a larger tracking error smoothly, for more time per slot.
    pub horizon: usize,
    /// SINR margin (dB) the beams are designed with against the tracking error: more closes
    /// the link in more slots, for more radio power.
    pub link_margin_db: f64,
    /// Position margins (dB) tried in order when the robust design does not fit `p_max`
    /// (step 1; each at most `link_margin_db`).
    pub position_margins_db: Vec<f64>,
    /// Least position margin (dB) the later steps design with (at most `link_margin_db`).
    pub least_margin_db: f64,
    /// Factor on each slot's sensing share: more senses a target's requirement sooner, for
    /// more sensing power.
    pub sensing_margin: f64,
    /// Radial tracking error (m) of the USV the hovering beams are robust to.
    pub usv_tolerance: f64,
    /// How far (m) a hovering re-solve may move the USV's remaining path from the offline one.
    pub hover_trust: f64,
    /// Speed cap (m/s) of a flying stage's last slot, so that the UAV can stop at the hover
    /// point.
    pub arrival_speed: f64,
    /// Fractions of the way from a target's share to its whole remaining requirement that a
    /// hover slot under fading tries to sense ahead, in order (step 0). Empty: no sensing
    /// ahead.
    pub sense_ahead: Vec<f64>,
    /// Design outage probabilities the link is relaxed to, in order (steps 3 and 4): more
    /// and higher ones keep more sensing in a fade, for more outage.
    pub relaxed_outages: Vec<f64>,
    /// Most slots a hover is lengthened by when the loop learns the channel (step 3): more
    /// leaves fewer targets short under long fades, at a slot of hover energy each.
    pub max_hover_extension: usize,
    /// Most slots a hover is lengthened by under channel state `none`, where a slot more buys
    /// sensing time but no better link.
    pub max_hover_extension_blind: usize,
    /// The last slots of a hover's lengthening (`max_hover_extension`) in which a target is
    /// still short give the link up for sensing rather than share `p_max` with it (step 3):
    /// more trades more outage slots (their data buffered) for fewer targets short.
    pub lost_link_repeats: usize,
    /// Most of a slot's sensing (a fraction) that closing in on the USV may give up for a
    /// lower outage probability.
    pub close_in_sensing_cost: f64,
    /// Fraction of `p_max` the link alone may need where the UAV closes in: smaller closes in
    /// farther.
    pub close_in_power_fraction: f64,
    /// Scales of every share tried (the last ones too) when even the last shares do not fit
    /// beside the most relaxed link (step 5), before sensing nothing.
    pub last_resort_scales: Vec<f64>,
    /// Bisection steps of the largest fraction of the shares that fits (steps 2 and 3, and a
    /// slot given to sensing): the fraction is found to `2^-n` (6: to 1/64), one P6 solve each.
    pub share_bisections: usize,
    /// Bisection steps in log gain of the least design gain at which the link fits beside the
    /// last shares (step 4, last): more finds the link's most power more closely (14: to
    /// 0.0024 dB over `link_gain_span` 10⁴), one P6 solve each.
    pub link_gain_bisections: usize,
    /// Factor above the most relaxed bound's gain up to which step 4's last bisection looks
    /// for a design gain at which the link fits beside the last shares.
    pub link_gain_span: f64,
    /// Design gain (over the nominal channel) of the link in a slot given to sensing (steps 2
    /// and 5): high enough that the link's constraint costs nothing beside the sensing.
    pub lost_link_gain: f64,
}

impl Default for ReplannerOptions {
    fn default() -> Self {
        Self {
            iterations: 4,
            horizon: 10,
            link_margin_db: 0.5,
            position_margins_db: vec![1.0, 0.5, 0.2, 0.05],
            least_margin_db: 0.05,
            sensing_margin: 1.03,
            usv_tolerance: 1.5,
            hover_trust: 0.5,
            arrival_speed: 4.0,
            sense_ahead: vec![1.0, 0.75, 0.5, 0.25],
            relaxed_outages: vec![1e-3, 1e-2, 0.1, 0.3, 0.5, 0.7, 0.9, 0.99],
            max_hover_extension: 14,
            max_hover_extension_blind: 3,
            lost_link_repeats: 2,
            close_in_sensing_cost: 0.1,
            close_in_power_fraction: 0.5,
            last_resort_scales: vec![0.8, 0.5],
            share_bisections: 6,
            link_gain_bisections: 14,
            link_gain_span: 1e4,
            lost_link_gain: 1e6,
        }
    }
}

/// A [`PlannerOptions`] value out of its range: the key as a scenario file writes it
/// (`planner.search.screen_margin`), the value and the allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key} = {value}: must be {range}")]
pub struct OptionsError {
    /// The key, from the `[planner]` table (`planner.search.screen_margin`).
    pub key: String,
    /// The value given, as written.
    pub value: String,
    /// What the key allows (`in [0, 1]`, `each in [1, 10000], at most 16 values`).
    pub range: String,
}

/// Most values of a list-valued option.
pub const MAX_LIST_LEN: usize = 16;

/// Collects the first out-of-range value.
struct Check {
    table: &'static str,
    first: Option<OptionsError>,
}

impl Check {
    fn fail(&mut self, key: &str, value: String, range: String) {
        if self.first.is_none() {
            self.first = Some(OptionsError {
                key: format!("planner.{}.{key}", self.table),
                value,
                range,
            });
        }
    }

    /// A number in `[lo, hi]`.
    fn real(&mut self, key: &str, v: f64, lo: f64, hi: f64) {
        if !(v.is_finite() && lo <= v && v <= hi) {
            self.fail(key, v.to_string(), format!("in [{lo}, {hi}]"));
        }
    }

    /// A count in `[lo, hi]`.
    fn count(&mut self, key: &str, v: usize, lo: usize, hi: usize) {
        if !(lo..=hi).contains(&v) {
            self.fail(key, v.to_string(), format!("an integer in [{lo}, {hi}]"));
        }
    }

    /// A list of at most [`MAX_LIST_LEN`] numbers, each in `[lo, hi]` (and increasing where
    /// `increasing`).
    fn list(&mut self, key: &str, v: &[f64], lo: f64, hi: f64, increasing: bool) {
        let order = if increasing { ", increasing" } else { "" };
        let range = format!("a list of at most {MAX_LIST_LEN} values, each in [{lo}, {hi}]{order}");
        let bad = v.len() > MAX_LIST_LEN
            || v.iter().any(|x| !(x.is_finite() && lo <= *x && *x <= hi))
            || (increasing && v.windows(2).any(|w| w[0] >= w[1]));
        if bad {
            let shown: Vec<String> = v.iter().map(f64::to_string).collect();
            self.fail(key, format!("[{}]", shown.join(", ")), range);
        }
    }

    fn done(self) -> Result<(), OptionsError> {
        self.first.map_or(Ok(()), Err)
    }
}

impl PlannerOptions {
    /// Checks every field's range; the error names the first key out of range
    /// (`planner.search.screen_margin`) and what it allows.
    pub fn validate(&self) -> Result<(), OptionsError> {
        self.search.validate()?;
        self.mission.validate()?;
        self.replanner.validate()
    }
}

impl SearchOptions {
    /// Checks the ranges of the `[planner.search]` table.
    pub fn validate(&self) -> Result<(), OptionsError> {
        let mut c = Check {
            table: "search",
            first: None,
        };
        c.real("near_above", self.near_above, 0.0, 1000.0);
        c.real("start_margin", self.start_margin, 0.0, 10.0);
        c.count("pre_screened", self.pre_screened, 1, 100_000);
        c.real("screen_margin", self.screen_margin, 0.0, 1.0);
        c.count("max_refined", self.max_refined, 0, 1000);
        c.list("standoff_caps", &self.standoff_caps, 1.0, 10_000.0, false);
        c.real("free_margin", self.free_margin, 0.0, 1.0);
        c.count("redrawn", self.redrawn, 0, 1000);
        c.count("unprobed_refined", self.unprobed_refined, 0, 1000);
        c.real("tighter_margin", self.tighter_margin, 0.0, 1.0);
        c.real("again_margin", self.again_margin, 0.0, 1.0);
        c.done()
    }
}

impl MissionOptions {
    /// Checks the ranges of the `[planner.mission]` table.
    pub fn validate(&self) -> Result<(), OptionsError> {
        let mut c = Check {
            table: "mission",
            first: None,
        };
        c.real("skip_above", self.skip_above, 0.0, 1.0);
        c.count("max_extra_hover_slots", self.max_extra_hover_slots, 0, 4096);
        c.done()
    }
}

impl ReplannerOptions {
    /// Checks the ranges of the `[planner.replanner]` table.
    pub fn validate(&self) -> Result<(), OptionsError> {
        let mut c = Check {
            table: "replanner",
            first: None,
        };
        c.count("iterations", self.iterations, 1, 100);
        c.count("horizon", self.horizon, 1, 10_000);
        c.real("link_margin_db", self.link_margin_db, 0.0, 10.0);
        c.list(
            "position_margins_db",
            &self.position_margins_db,
            0.0,
            10.0,
            false,
        );
        c.real("least_margin_db", self.least_margin_db, 0.0, 10.0);
        c.real("sensing_margin", self.sensing_margin, 1.0, 2.0);
        c.real("usv_tolerance", self.usv_tolerance, 0.0, 100.0);
        c.real("hover_trust", self.hover_trust, 0.01, 100.0);
        c.real("arrival_speed", self.arrival_speed, 0.1, 100.0);
        c.list("sense_ahead", &self.sense_ahead, 0.0, 1.0, false);
        c.list("relaxed_outages", &self.relaxed_outages, 1e-6, 0.999, true);
        c.count("max_hover_extension", self.max_hover_extension, 0, 1000);
        c.count(
            "max_hover_extension_blind",
            self.max_hover_extension_blind,
            0,
            1000,
        );
        c.count("lost_link_repeats", self.lost_link_repeats, 0, 1000);
        c.real(
            "close_in_sensing_cost",
            self.close_in_sensing_cost,
            0.0,
            1.0,
        );
        c.real(
            "close_in_power_fraction",
            self.close_in_power_fraction,
            0.01,
            1.0,
        );
        c.list(
            "last_resort_scales",
            &self.last_resort_scales,
            0.0,
            1.0,
            false,
        );
        c.count("share_bisections", self.share_bisections, 0, 30);
        c.count("link_gain_bisections", self.link_gain_bisections, 0, 60);
        c.real("link_gain_span", self.link_gain_span, 1.0, 1e8);
        c.real("lost_link_gain", self.lost_link_gain, 1.0, 1e12);
        c.done()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_defaults_are_in_range() {
        PlannerOptions::default().validate().unwrap();
    }

    #[test]
    fn an_out_of_range_value_names_its_key_and_range() {
        let mut o = PlannerOptions::default();
        o.search.screen_margin = 2.0;
        let e = o.validate().unwrap_err();
        assert_eq!(e.key, "planner.search.screen_margin");
        assert_eq!(
            e.to_string(),
            "planner.search.screen_margin = 2: must be in [0, 1]"
        );
        let mut o = PlannerOptions::default();
        o.replanner.relaxed_outages = vec![0.1, 0.01];
        let e = o.validate().unwrap_err();
        assert_eq!(e.key, "planner.replanner.relaxed_outages");
        assert!(e.range.contains("increasing"), "{e}");
        let mut o = PlannerOptions::default();
        o.mission.max_extra_hover_slots = 5000;
        assert_eq!(
            o.validate().unwrap_err().to_string(),
            "planner.mission.max_extra_hover_slots = 5000: must be an integer in [0, 4096]"
        );
        let mut o = PlannerOptions::default();
        o.replanner.share_bisections = 31;
        assert_eq!(
            o.validate().unwrap_err().to_string(),
            "planner.replanner.share_bisections = 31: must be an integer in [0, 30]"
        );
        let mut o = PlannerOptions::default();
        o.replanner.lost_link_gain = 0.5;
        assert_eq!(
            o.validate().unwrap_err().to_string(),
            "planner.replanner.lost_link_gain = 0.5: must be in [1, 1000000000000]"
        );
        let mut o = PlannerOptions::default();
        o.search.near_above = f64::NAN;
        assert_eq!(o.validate().unwrap_err().key, "planner.search.near_above");
    }
}
