//! The electric drive, written once: the traction ([`Traction`]: wheel to
//! DC bus) over a DC supply ([`DcSupply`]: what feeds and takes the bus,
//! the BEV's battery or the FCEV's fuel cell with its buffer). The traction
//! decides the drive side of a step; the supply its limits on the bus,
//! its step, its summary part and its record columns.

use super::{Bound, ElectricEval, ElectricOut, Traction, TractionRecord, ALL_BOUNDS, DRIVE_BOUNDS};
use crate::model::drive::summary::TripEnd;
use crate::model::drive::DriveSummary;
use crate::model::drive::{
    Departure, Drive, DriveKind, DriveRecord, SharedPass, StartDraw, StepInput, StepOutput,
    StoreEmpty, Wheel, WheelSlope,
};
use std::fmt::Debug;

/// What feeds an electric drive's DC bus (signs: a supply's power > 0
/// gives to the bus).
pub trait DcSupply {
    /// The supply's state (small, `Copy`).
    type State: Copy + Debug;
    /// A step's limits on the bus.
    type Limits: Copy;
    /// Which drive the traction over this supply is.
    const KIND: DriveKind;

    /// The state at departure and what departure took.
    fn start(&self, d: &Departure) -> (Self::State, StartDraw);
    /// The en-route heater's power in state `s`, W.
    fn heater_w(&self, s: &Self::State) -> f64;
    /// Limits that leave the supply's out (none, and no load).
    fn unlimited(&self) -> Self::Limits;
    /// The limits of a step from `s` with the DC loads `p_load_w` besides
    /// the traction.
    fn limits(&self, s: &Self::State, p_load_w: f64) -> Self::Limits;
    /// The DC loads besides the traction under `lim`, W.
    fn p_other(lim: &Self::Limits) -> f64;
    /// What the bus can give under `lim`, loads included, W.
    fn max_supply_w(&self, lim: &Self::Limits) -> f64;
    /// What the bus can take under `lim` besides the loads, W (positive).
    fn charge_allow_w(&self, lim: &Self::Limits) -> f64;
    /// [`DcSupply::max_supply_w`] where it does not depend on the state
    /// (then the supply's slack has a closed-form slope), else `None`.
    fn fixed_supply_w(&self) -> Option<f64>;
    /// Takes a step whose traction is `out` from `s` under `lim`.
    fn step(
        &self,
        s: &Self::State,
        lim: &Self::Limits,
        out: &ElectricOut,
        input: &StepInput,
    ) -> (Self::State, StepOutput, Option<StoreEmpty>);
    /// The energy trip `t` took, J.
    fn spent_j(&self, t: &TripEnd<Self::State>) -> f64;
    /// The supply's part of the summary of trip `t`.
    fn summary(&self, t: &TripEnd<Self::State>) -> DriveSummary;
    /// The supply's columns of a recorded step (the traction's are
    /// `traction`), from `before` under `lim` to `after` with output `o`.
    fn record(
        &self,
        traction: TractionRecord,
        before: &Self::State,
        lim: &Self::Limits,
        after: &Self::State,
        o: &StepOutput,
    ) -> DriveRecord;
}

/// An electric drive of one vehicle at one step: its traction over the
/// supply `S`.
#[derive(Debug, Clone, Copy)]
pub struct ElectricDrive<'a, S> {
    /// Driveline, motor, inverter.
    pub traction: Traction<'a>,
    /// What feeds the bus.
    pub supply: S,
}

impl<S: DcSupply> Drive for ElectricDrive<'_, S> {
    type State = S::State;
    type Limits = S::Limits;
    type Eval = ElectricEval;
    type Out = ElectricOut;
    type Bound = Bound;

    const BOUNDS: &'static [Bound] = ALL_BOUNDS;
    const KIND: DriveKind = S::KIND;

    #[inline]
    fn start(&self, d: &Departure) -> (S::State, StartDraw) {
        self.supply.start(d)
    }

    #[inline(always)]
    fn heater_w(&self, s: &S::State) -> f64 {
        self.supply.heater_w(s)
    }

    #[inline(always)]
    fn limits(&self, s: &S::State, p_load_w: f64) -> S::Limits {
        self.supply.limits(s, p_load_w)
    }

    #[inline(always)]
    fn eval(&self, w: &Wheel, lim: &S::Limits) -> (ElectricEval, bool) {
        self.eval_in::<false>(w, lim)
    }

    #[inline(always)]
    fn out(e: &ElectricEval) -> ElectricOut {
        e.out()
    }

    #[inline(always)]
    fn slack(&self, w: &Wheel, e: &ElectricEval, lim: &S::Limits, bound: Bound) -> f64 {
        self.traction.slack(
            w.p_wheel,
            e,
            bound,
            S::p_other(lim),
            self.supply.max_supply_w(lim),
        )
    }

    #[inline(always)]
    fn slack_slope(&self, _: &Wheel, e: &ElectricEval, b: Bound, d: &WheelSlope) -> Option<f64> {
        match self.supply.fixed_supply_w() {
            Some(max_supply_w) => self.traction.slack_slope(e, b, d, max_supply_w),
            // (The supply bound's slope needs its limit, which moves with
            // the state: the search brackets it; the drive's own limits'
            // slopes do not read it.)
            None if b == Bound::Supply => None,
            None => self.traction.slack_slope(e, b, d, 1.0),
        }
    }

    #[inline(always)]
    fn step(
        &self,
        s: &S::State,
        lim: &S::Limits,
        out: &ElectricOut,
        input: &StepInput,
    ) -> (S::State, StepOutput, Option<StoreEmpty>) {
        self.supply.step(s, lim, out, input)
    }

    fn spent_j(&self, t: &TripEnd<S::State>) -> f64 {
        self.supply.spent_j(t)
    }

    fn summary(&self, t: &TripEnd<S::State>) -> DriveSummary {
        self.supply.summary(t)
    }

    fn record(
        &self,
        before: &S::State,
        lim: &S::Limits,
        e: &ElectricEval,
        after: &S::State,
        o: &StepOutput,
    ) -> DriveRecord {
        let traction = TractionRecord {
            motor_speed_radps: e.omega,
            motor_torque_nm: e.torque,
            motor_efficiency: self.traction.efficiency(e),
            motor_electrical_w: e.p_el,
        };
        self.supply.record(traction, before, lim, after, o)
    }
}

impl<S: DcSupply> ElectricDrive<'_, S> {
    /// The traction's evaluation under `lim` (with `OWN` the supply's
    /// limits left out).
    #[inline(always)]
    fn eval_in<const OWN: bool>(&self, w: &Wheel, lim: &S::Limits) -> (ElectricEval, bool) {
        self.traction
            .eval::<OWN>(w, S::p_other(lim), self.supply.max_supply_w(lim), || {
                self.supply.charge_allow_w(lim)
            })
    }
}

impl<S: DcSupply> SharedPass for ElectricDrive<'_, S> {
    const OWN_BOUNDS: &'static [Bound] = DRIVE_BOUNDS;

    fn unlimited(&self) -> S::Limits {
        self.supply.unlimited()
    }

    #[inline(always)]
    fn eval_own(&self, w: &Wheel, lim: &S::Limits) -> (ElectricEval, bool) {
        self.eval_in::<true>(w, lim)
    }

    #[inline(always)]
    fn within_own(&self, w: &Wheel, e: &ElectricEval) -> bool {
        self.traction.within(w.p_wheel, e)
    }

    #[inline(always)]
    fn dc_w(e: &ElectricEval) -> f64 {
        e.p_dc
    }

    #[inline(always)]
    fn stores_allow(&self, lim: &S::Limits, peak_dc_w: f64) -> bool {
        peak_dc_w + S::p_other(lim) <= self.supply.max_supply_w(lim)
    }

    #[inline(always)]
    fn shared_holds(&self, lim: &S::Limits, out: &ElectricOut, p_wheel: f64, peak: f64) -> bool {
        self.traction.shared_holds(
            p_wheel,
            out.p_dc_free,
            peak,
            S::p_other(lim),
            self.supply.max_supply_w(lim),
            || self.supply.charge_allow_w(lim),
        )
    }
}
