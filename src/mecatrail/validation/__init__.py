"""The same train in a contact-physics engine (MuJoCo), compared with the ideal model.

Needs the optional extra ``physics`` (``pip install mecatrail[physics]``), which installs
``mujoco``. Modules: :mod:`~mecatrail.validation.options` (the physics options),
:mod:`~mecatrail.validation.rollers` (the roller barrel and the rolling radius),
:mod:`~mecatrail.validation.mjcf` (the generated model), :mod:`~mecatrail.validation.engine`
(the model compiled and stepped), :mod:`~mecatrail.validation.motions` (the motions compared),
:mod:`~mecatrail.validation.compare` (the comparison and its report).
"""
