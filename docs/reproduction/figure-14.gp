set terminal pngcairo size 900,650 enhanced font ',11'
set output 'docs/reproduction/figure-14.png'
set title 'Figure 14: field response k = 1986 kN/m^(n+2), n = 0.69 and the selected soils (plate 0.4 m)' noenhanced
set xlabel 'sinkage z [mm]'
set ylabel 'pressure p [kPa]'
set grid
set key left top box opaque
set xrange [0:86.9396]
set yrange [0:*]
plot 'docs/reproduction/figure-14.dat' index 0 using 1:2 with points pt 6 ps 0.7 lc rgb '#d62728' title 'Eq. 6 and L2: SF 0.2, POF -60 N, pre-compression 0.15 m, DEM', \
     'docs/reproduction/figure-14.dat' index 1 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 2111, n = 0.71', \
     'docs/reproduction/figure-14.dat' index 2 using 1:2 with lines lw 3 dt 2 lc rgb 'black' title 'field: k = 1986, n = 0.69 (Variable hill climb, dry)'
