# A slope from a digital elevation model (needs the gis extra: pip install 'runout[gis]').
# dem/valley.tif: a synthetic 5 m DEM of a valley side in UTM zone 32N (EPSG:32632), written
# by dem/make_example.py; dem/fall-line.geojson: the bed of a gully down it, digitised every
# 25 m. The ground is sampled along the line every 5 m (the cell size) by cubic
# convolution, and read as a smoothing spline at the noise the raster shows. Released 60 m
# down the line on the 38° slope, the block leaves the ground at a convex rock lip, flies over the 60° wall below it, lands on the talus apron and comes to
# rest on the valley floor, past the foot. The stop gains easting and northing; `runout
# simulate --geojson FILE` writes the run on the map and `runout profile --csv FILE` the
# sampled ground line.
name: gully on a valley side (DEM)
track:
  dem:
    raster: dem/valley.tif
    path: dem/fall-line.geojson
release: {x: 60.0}
friction: {mu: 0.35}
