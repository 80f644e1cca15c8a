"""Tables on disk, knowing nothing of trains: the one checked reader and the one writer.

* :mod:`~mecatrail.formats.reader`: a CSV, JSON or Parquet file to named columns
  (:func:`~mecatrail.formats.reader.read_columns`), every cell checked;
* :mod:`~mecatrail.formats.cells`: the columns read (:class:`~mecatrail.formats.cells.Columns`),
  the bad cells, and the checks every format shares;
* :mod:`~mecatrail.formats.csvreader`: CSV text to columns (pyarrow's reader where it takes the
  file, else cell by cell);
* :mod:`~mecatrail.formats.csvwriter`: columns to CSV bytes, one spelling that reads back to
  the same doubles;
* :mod:`~mecatrail.formats.writer`: a table written as CSV, JSON or Parquet by its suffix.

What the columns mean (a trajectory of a train, a log, a sweep) is the business of the
layers above: :mod:`mecatrail.io.readback`, :mod:`mecatrail.estimation.log`,
:mod:`mecatrail.io.dataset`.
"""
