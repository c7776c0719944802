"""Ground casualty risk of an uncontrolled re-entry (issue 11), plain Python and numpy (the
gateway may import it):

* :mod:`.latitude` - the impact latitude distribution of a circular orbit (time per latitude;
  the orbit's geometry is :mod:`models.ground_track`);
* :mod:`.population` - the world population per cell and latitude band for a stated year;
* :mod:`.assessment` - the casualty area of a fragment, the effective population density and
  the expected number of casualties (one function each);
* :mod:`.rules` - the thresholds a licence is judged against (data).
"""
