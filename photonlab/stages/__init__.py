"""The lecture's stages, one small module each, every one a pure function of arrays.

========================  =====================================  ============================
module                    slide                                  reference functions
========================  =====================================  ============================
:mod:`.sampling`          (the warps the other stages use)       frames, hemisphere, cones
:mod:`.emission`          Photon emission, point and square      ``point_emission``, ...
:mod:`.scattering`        Photon scattering, Fresnel, Snell      ``reflect``, ``refract``, ``fresnel``
:mod:`.roulette`          Russian roulette                       ``russian_roulette``
:mod:`.brdf`              Sampling a BRDF                        ``sample_brdf``
:mod:`.storage`           Surface interactions, the two maps     ``store_photon``
:mod:`.aiming`            caustic photons aimed at specular      ``aim_at_spheres``
:mod:`.media`             the glass a ray travels in             ``glass_crossing``
========================  =====================================  ============================
"""
