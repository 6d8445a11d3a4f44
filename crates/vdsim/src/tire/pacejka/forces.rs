//! The Magic Formula's force equations: the load dependence, the pure-slip
//! forces Fx0 and Fy0, their combined-slip weighting, and the stiffnesses
//! and relaxation lengths at a load.

use super::MagicFormula;

impl MagicFormula {
    /// The scaled nominal load Fz0' = LFZO FNOMIN, N.
    #[inline]
    pub fn fz0(&self) -> f64 {
        self.lfzo * self.fnomin
    }

    /// The longitudinal friction coefficient mux at dfz (MF 6.x: with the
    /// pressure factor 1 + PPX3 dpi + PPX4 dpi^2).
    #[inline]
    pub(super) fn mux(&self, dfz: f64) -> f64 {
        let pressure = 1.0 + self.ppx3 * self.dpi + self.ppx4 * self.dpi * self.dpi;
        (self.pdx1 + self.pdx2 * dfz) * pressure * self.lmux
    }

    /// The lateral friction coefficient muy at dfz (MF 6.x: with the
    /// pressure factor 1 + PPY3 dpi + PPY4 dpi^2).
    #[inline]
    pub(super) fn muy(&self, dfz: f64) -> f64 {
        let pressure = 1.0 + self.ppy3 * self.dpi + self.ppy4 * self.dpi * self.dpi;
        (self.pdy1 + self.pdy2 * dfz) * pressure * self.lmuy
    }

    #[inline]
    pub(super) fn dx(&self, fz: f64, dfz: f64) -> f64 {
        self.mux(dfz) * fz
    }

    #[inline]
    pub(super) fn dy(&self, fz: f64, dfz: f64) -> f64 {
        self.muy(dfz) * fz
    }

    /// The friction scaling of the vertical shifts: LMU in MF 5.2, the
    /// degressive LMU' = 10 LMU / (1 + 9 LMU) in MF 6.x.
    #[inline]
    pub(super) fn shift_scale(&self, lmu: f64) -> f64 {
        if self.version.is_mf6() { 10.0 * lmu / (1.0 + 9.0 * lmu) } else { lmu }
    }

    /// The cornering stiffness dFy/dalpha at alpha = 0 of the pure-slip
    /// formula, N/rad (negative, as the file's PKY1):
    /// Ky = PKY1 Fz0' sin(2 atan(Fz / (PKY2 Fz0'))) LKY in MF 5.2;
    /// Ky = PKY1 Fz0' (1 + PPY1 dpi) sin(PKY4 atan(Fz / (PKY2 (1 + PPY2 dpi) Fz0'))) LKY
    /// in MF 6.x.
    pub fn cornering_stiffness(&self, fz: f64) -> f64 {
        let fz0 = self.fz0();
        let (p1, p2) = (1.0 + self.ppy1 * self.dpi, 1.0 + self.ppy2 * self.dpi);
        self.pky1 * fz0 * p1 * (self.pky4 * (fz / (self.pky2 * p2 * fz0)).atan()).sin() * self.lky
    }

    /// The longitudinal slip stiffness dFx/dkappa at kappa = 0, N:
    /// Kx = Fz (PKX1 + PKX2 dfz) exp(PKX3 dfz) LKX (MF 6.x: times
    /// 1 + PPX1 dpi + PPX2 dpi^2).
    pub fn slip_stiffness(&self, fz: f64) -> f64 {
        let dfz = (fz - self.fz0()) / self.fz0();
        let pressure = 1.0 + self.ppx1 * self.dpi + self.ppx2 * self.dpi * self.dpi;
        fz * (self.pkx1 + self.pkx2 * dfz) * (self.pkx3 * dfz).exp() * pressure * self.lkx
    }

    /// The relaxation lengths (sigma_alpha, sigma_kappa) in m at load `fz`
    /// (N), each None where the file lacks its coefficients, camber 0. MF
    /// 5.2 (PTY1 and PTY2, or PTX1, with UNLOADED_RADIUS R0):
    ///
    /// ```text
    /// sigma_alpha = PTY1 sin(2 atan(Fz / (PTY2 Fz0'))) R0 LFZO LSGAL
    /// sigma_kappa = Fz (PTX1 + PTX2 dfz) exp(-PTX3 dfz) (R0 / FNOMIN) LSGKP
    /// ```
    ///
    /// MF 6.x (LATERAL_STIFFNESS, LONGITUDINAL_STIFFNESS): the slip
    /// stiffness over the carcass stiffness,
    ///
    /// ```text
    /// sigma_alpha = |Ky| / Cfy,  Cfy = LATERAL_STIFFNESS (1 + PCFY1 dfz + PCFY2 dfz^2)(1 + PCFY3 dpi)
    /// sigma_kappa = Kx / Cfx,    Cfx = LONGITUDINAL_STIFFNESS (1 + PCFX1 dfz + PCFX2 dfz^2)(1 + PCFX3 dpi)
    /// ```
    ///
    /// Below a tenth of the nominal load the lengths of that load are used
    /// (the formulas go to 0 with Fz, which would make a lightly loaded
    /// tire's lag arbitrarily stiff while it gives almost no force).
    pub fn relaxation_lengths(&self, fz: f64) -> (Option<f64>, Option<f64>) {
        let usable = |s: Option<f64>| s.filter(|s| s.is_finite() && *s > 0.0);
        let fz = fz.max(0.1 * self.fz0());
        let dfz = (fz - self.fz0()) / self.fz0();
        if self.version.is_mf6() {
            let carcass = |stiffness: f64, c1: f64, c2: f64, c3: f64| {
                (stiffness > 0.0).then_some(stiffness * (1.0 + c1 * dfz + c2 * dfz * dfz) * (1.0 + c3 * self.dpi))
            };
            let lateral = carcass(self.lateral_stiffness, self.pcfy1, self.pcfy2, self.pcfy3)
                .map(|c| self.cornering_stiffness(fz).abs() / c);
            let longitudinal = carcass(self.longitudinal_stiffness, self.pcfx1, self.pcfx2, self.pcfx3)
                .map(|c| self.slip_stiffness(fz) / c);
            return (usable(lateral), usable(longitudinal));
        }
        let r0 = self.unloaded_radius;
        if r0.is_nan() || r0 <= 0.0 {
            return (None, None);
        }
        let lateral = (self.pty1 != 0.0 && self.pty2 != 0.0)
            .then(|| self.pty1 * (2.0 * (fz / (self.pty2 * self.fz0())).atan()).sin() * r0 * self.lfzo * self.lsgal);
        let longitudinal = (self.ptx1 != 0.0)
            .then(|| fz * (self.ptx1 + self.ptx2 * dfz) * (-self.ptx3 * dfz).exp() * (r0 / self.fnomin) * self.lsgkp);
        (usable(lateral), usable(longitudinal))
    }

    /// Pure-slip longitudinal force Fx0 (N) at slip ratio `kappa` and load
    /// `fz` (N).
    pub fn fx0(&self, kappa: f64, fz: f64) -> f64 {
        let dfz = (fz - self.fz0()) / self.fz0();
        let kx = kappa + (self.phx1 + self.phx2 * dfz) * self.lhx;
        let cx = self.pcx1 * self.lcx;
        let dx = self.dx(fz, dfz);
        let ex = ((self.pex1 + self.pex2 * dfz + self.pex3 * dfz * dfz) * (1.0 - self.pex4 * kx.signum()) * self.lex)
            .min(1.0);
        let bx = self.slip_stiffness(fz) / (cx * dx);
        let svx = fz * (self.pvx1 + self.pvx2 * dfz) * self.lvx * self.shift_scale(self.lmux);
        dx * (cx * (bx * kx - ex * (bx * kx - (bx * kx).atan())).atan()).sin() + svx
    }

    /// Pure-slip lateral force Fy0 (N) at alpha* = tan(alpha) `tan_alpha` and
    /// load `fz` (N), with the friction coefficient muy it used.
    pub(super) fn fy0_and_mu(&self, tan_alpha: f64, fz: f64) -> (f64, f64) {
        let dfz = (fz - self.fz0()) / self.fz0();
        let ay = tan_alpha + (self.phy1 + self.phy2 * dfz) * self.lhy;
        let cy = self.pcy1 * self.lcy;
        let muy = self.muy(dfz);
        let dy = muy * fz;
        let ey = ((self.pey1 + self.pey2 * dfz) * (1.0 - self.pey3 * ay.signum()) * self.ley).min(1.0);
        let by = self.cornering_stiffness(fz) / (cy * dy);
        let svy = fz * (self.pvy1 + self.pvy2 * dfz) * self.lvy * self.shift_scale(self.lmuy);
        (dy * (cy * (by * ay - ey * (by * ay - (by * ay).atan())).atan()).sin() + svy, muy)
    }

    /// Pure-slip lateral force Fy0 (N) at slip angle `alpha` (rad) and load
    /// `fz` (N).
    pub fn fy0(&self, alpha: f64, fz: f64) -> f64 {
        self.fy0_and_mu(alpha.tan(), fz).0
    }

    /// Combined-slip forces (Fx, Fy) in N at slip angle `alpha` (rad), slip
    /// ratio `kappa` and load `fz` (N); none at fz <= 0: ([`Self::fx`],
    /// [`Self::fy`]).
    #[inline]
    pub fn forces(&self, alpha: f64, kappa: f64, fz: f64) -> (f64, f64) {
        if fz <= 0.0 {
            return (0.0, 0.0); // a NaN load goes on, to be reported
        }
        // tan(alpha) and dfz once for both (the step loop's combined-slip
        // case: evaluate 1.38 ms against 1.90 ms computing them in each,
        // the tire_fit bench's 3,232 rows).
        let (tan_alpha, dfz) = (alpha.tan(), (fz - self.fz0()) / self.fz0());
        (self.fx_at(tan_alpha, dfz, kappa, fz), self.fy_at(tan_alpha, dfz, kappa, fz))
    }

    /// The combined-slip weight cos(C atan(B s - E (B s - atan(B s)))) at
    /// s over its value at the shift (Gxa or Gyk).
    #[inline]
    pub(super) fn weight(b: f64, c: f64, e: f64, s: f64, shift: f64) -> f64 {
        let g = |x: f64| (c * (b * x - e * (b * x - (b * x).atan())).atan()).cos();
        g(s) / g(shift)
    }

    /// Combined-slip longitudinal force Fx = Gxa Fx0 (N) at slip angle
    /// `alpha` (rad), slip ratio `kappa` and load `fz` (N), fz > 0.
    /// Evaluated at every kappa, 0 too: the formula is continuous there
    /// (its shifts give a force at zero slip).
    pub fn fx(&self, alpha: f64, kappa: f64, fz: f64) -> f64 {
        self.fx_at(alpha.tan(), (fz - self.fz0()) / self.fz0(), kappa, fz)
    }

    /// [`Self::fx`] at alpha* = tan(alpha) `tan_alpha` and dfz.
    #[inline]
    pub(super) fn fx_at(&self, tan_alpha: f64, dfz: f64, kappa: f64, fz: f64) -> f64 {
        let bxa = self.rbx1 * (self.rbx2 * kappa).atan().cos() * self.lxal;
        let exa = (self.rex1 + self.rex2 * dfz).min(1.0);
        Self::weight(bxa, self.rcx1, exa, tan_alpha + self.rhx1, self.rhx1) * self.fx0(kappa, fz)
    }

    /// Combined-slip lateral force Fy = Gyk Fy0 + SVyk (N) at slip angle
    /// `alpha` (rad), slip ratio `kappa` and load `fz` (N), fz > 0.
    pub fn fy(&self, alpha: f64, kappa: f64, fz: f64) -> f64 {
        self.fy_at(alpha.tan(), (fz - self.fz0()) / self.fz0(), kappa, fz)
    }

    /// [`Self::fy`] at alpha* = tan(alpha) `tan_alpha` and dfz.
    #[inline]
    pub(super) fn fy_at(&self, tan_alpha: f64, dfz: f64, kappa: f64, fz: f64) -> f64 {
        let (fy0, muy) = self.fy0_and_mu(tan_alpha, fz);
        let shyk = self.rhy1 + self.rhy2 * dfz;
        let byk = self.rby1 * (self.rby2 * (tan_alpha - self.rby3)).atan().cos() * self.lyka;
        let eyk = (self.rey1 + self.rey2 * dfz).min(1.0);
        let gyk = Self::weight(byk, self.rcy1, eyk, kappa + shyk, shyk);
        let svyk = muy
            * fz
            * (self.rvy1 + self.rvy2 * dfz)
            * (self.rvy4 * tan_alpha).atan().cos()
            * (self.rvy5 * (self.rvy6 * kappa).atan()).sin()
            * self.lvyka;
        gyk * fy0 + svyk
    }
}
