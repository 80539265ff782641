"""Lesson 11's functions with switches for the typical mistakes (not a submission)."""
import numpy as np


def make(alpha_on_flux=False, shrink=True, counted_before=False, sqrt=True, scale_flux=True, guard=True,
         pi=True):
    def sppm_update(radius, count, flux, new_count, new_flux, alpha):
        kept = count + (new_count if alpha_on_flux else alpha * new_count)
        base = kept if counted_before else count
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = (base + alpha * new_count) / (base + new_count)
        if guard:
            ratio = np.where(base + new_count > 0, ratio, 1.0)
        if alpha_on_flux:
            new_flux = alpha * new_flux
        if not shrink:
            return radius, kept, flux + new_flux
        r = radius * (np.sqrt(ratio) if sqrt else ratio)
        return r, kept, (flux + new_flux) * (ratio[:, None] if scale_flux else 1.0)

    def sppm_radiance(flux, radius, n_emitted):
        return flux / ((np.pi if pi else 1.0) * radius[:, None] ** 2 * n_emitted)

    return sppm_update, sppm_radiance
