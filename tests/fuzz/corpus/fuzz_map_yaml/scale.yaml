image: map.pgm
mode: scale
resolution: 0.1
origin: [0.5, 0.5, 1.5707963]
negate: 1
occupied_thresh: 0.6
free_thresh: 0.25
