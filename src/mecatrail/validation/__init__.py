"""The same train in a contact-physics engine (MuJoCo), compared with the ideal model.

Needs the optional extra ``physics`` (``pip install mecatrail[physics]``), which installs
``mujoco``. Modules: :mod:`~mecatrail.validation.options` (the physics options),
:mod:`~mecatrail.validation.rollers` (the roller barrel and the rolling radius),
:mod:`~mecatrail.validation.specs` (wheel numbers), :mod:`~mecatrail.validation.mjcf` (the
generated model), :mod:`~mecatrail.validation.engine` (the model compiled, placed, driven),
:mod:`~mecatrail.validation.inspect` (rolling radius and roller angles read back),
:mod:`~mecatrail.validation.motions` (the motions compared),
:mod:`~mecatrail.validation.compare` (the comparison and :func:`validate`),
:mod:`~mecatrail.validation.report` (:class:`Validation`, what ``validate`` returns: the
comparisons, their table, JSON and figures), :mod:`~mecatrail.validation.figures` (a top view
of the generated model). The comparison's figures are drawn by
:mod:`mecatrail.present.comparison`.
"""
