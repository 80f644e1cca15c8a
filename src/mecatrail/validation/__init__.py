"""The same train in a contact-physics engine (MuJoCo), compared with the ideal model.

Needs the optional extra ``physics`` (``pip install mecatrail[physics]``), which installs
``mujoco``. Modules: :mod:`~mecatrail.validation.options` (the physics options),
:mod:`~mecatrail.validation.rollers` (the roller barrel and the rolling radius),
:mod:`~mecatrail.validation.specs` (wheel numbers), :mod:`~mecatrail.validation.mjcf` (the
generated model), :mod:`~mecatrail.validation.engine` (the model compiled, placed, driven),
:mod:`~mecatrail.validation.inspect` (rolling radius and roller angles read back),
:mod:`~mecatrail.validation.motions` (the motions compared),
:mod:`~mecatrail.validation.compare` (the comparison, its report and :func:`validate`),
:mod:`~mecatrail.validation.figures` (overlay figures and a top view).
"""
