"""The autograder: a student fills in one stage at a time and is graded by statistics.

How grading works
-----------------
Each lesson (``lessons/NN_name/``) has an ``exercise.py`` whose functions a student fills
in, and a *suite* of graded tests (:mod:`photonlab.grading.suites`). A graded test has two
halves that never share a process:

``collect``
    runs in a fresh child process (:mod:`.worker`, under a time and memory limit). It
    imports the student's file, calls the student's functions -- alone, or plugged into the
    reference pipeline -- and returns plain arrays. Every call is checked (shape, dtype,
    finiteness) and a mistake becomes a clear message, never a crash of the grader.
``judge``
    runs in the grader's own process on those arrays. It holds the expectations (analytic
    densities, stored reference probabilities, exact identities) that the student's code
    can therefore never change, and turns the statistics into points and feedback.

Statistical comparisons are held, per lesson run, to a family-wise false-failure rate of
:data:`~photonlab.grading.framework.ALPHA`, split over the lesson's comparisons with Šidák's
correction (:func:`photonlab.stats.sidak`).

Modules
-------
:mod:`.cli`             ``photonlab check`` and ``photonlab grade``
:mod:`.catalog`         the lessons, their functions, stubs and reference solutions
:mod:`.framework`       :class:`~.framework.Suite`, :class:`~.framework.Fail`, the context of a judge
:mod:`.checks`          the statistical tests with diagnoses for feedback
:mod:`.domain`          inputs over a stage's whole domain; the tests that a stage draws from its stream
:mod:`.student`         loading a student's file and checking what its functions return
:mod:`.runner`          running a lesson's tests (sandboxed or in-process)
:mod:`.worker`          the child process's entry point
:mod:`.report`          terminal output and Gradescope's ``results.json``
:mod:`.scenes`          the reference scenes and photon-path statistics
:mod:`.reference_data`  regenerates ``data/*.npz`` (``python -m photonlab.grading.reference_data``)
:mod:`.false_failures`  measures how often the reference fails (``python -m photonlab.grading.false_failures``)
:mod:`.mutation`        mutation testing of the suites (``python -m photonlab.grading.mutation``)
:mod:`.lesson_tools`    helpers for the lessons' walkthroughs

Importing this package imports nothing else, so ``photonlab --help`` stays fast.
"""
