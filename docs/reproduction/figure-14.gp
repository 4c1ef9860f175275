set terminal pngcairo size 900,650 enhanced font ',11'
set output 'docs/reproduction/figure-14.png'
set title 'Figure 14: field response k = 1986 kN/m^(n+2), n = 0.69 and the selected soils (plate 0.08 m)' noenhanced
set xlabel 'sinkage z [mm]'
set ylabel 'pressure p [kPa]'
set grid
set key left top box opaque
set xrange [0:26.9813]
set yrange [0:*]
plot 'docs/reproduction/figure-14.dat' index 0 using 1:2 with points pt 6 ps 0.7 lc rgb '#d62728' title 'Eq. 6: SF 0.4, POF -60 N, pre-compression 0.01 m, DEM', \
     'docs/reproduction/figure-14.dat' index 1 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 23672, n = 1.29', \
     'docs/reproduction/figure-14.dat' index 2 using 1:2 with points pt 6 ps 0.7 lc rgb '#2ca02c' title 'L2 (log): SF 0.4, POF -30 N, pre-compression 0.01 m, DEM', \
     'docs/reproduction/figure-14.dat' index 3 using 1:2 with lines lw 2 lc rgb '#2ca02c' title 'k = 6655, n = 0.99', \
     'docs/reproduction/figure-14.dat' index 4 using 1:2 with lines lw 3 dt 2 lc rgb 'black' title 'field: k = 1986, n = 0.69 (Variable hill climb, dry)'
