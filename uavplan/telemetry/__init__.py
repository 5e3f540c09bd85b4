"""Flight logs, odometry and analysis (Reibán 2021, section VIII-C and IX).

* :mod:`~uavplan.telemetry.schema`: the telemetry frame's columns and units;
* :mod:`~uavplan.telemetry.recorder`: :class:`FlightRecorder`, every state line on disk as it arrives;
* :mod:`~uavplan.telemetry.export`: XLSX and Parquet, and :func:`read_flight` for any of them;
* :mod:`~uavplan.telemetry.odometry`: dead reckoning from the state stream, and its error;
* :mod:`~uavplan.telemetry.reference`: the planned trajectory in time;
* :mod:`~uavplan.telemetry.analysis`: alignment, RMSE per axis (eq. 11), flight times, lengths;
* :mod:`~uavplan.telemetry.simulate`: a state stream flown offline by the emulator's drone model;
* :mod:`~uavplan.experiments`: the thesis's rooms flown on the emulator, recorded, analysed;
* :mod:`~uavplan.telemetry.thesis_results`: Tables IV–IX as the thesis's text gives them;
* :mod:`~uavplan.cli.analyze`: ``uavplan analyze``.

Nothing here imports pandas at import time; the functions that need it import it.
"""
