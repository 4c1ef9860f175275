set terminal pngcairo size 1520,1210 enhanced font ',10'
set output 'docs/reproduction/figure-11.png'
set multiplot layout 4,4 rowsfirst margins 0.06,0.98,0.05,0.934 spacing 0.06,0.062 title 'Figure 11 layout: pre-compression 0.1 m, plate 0.4 m (paper: 0.100 m, 0.4 m), sweep paper-coarse. Pull-off force (POF) across, static friction (SF) down' noenhanced
set xrange [0:144.899]
set yrange [0:470.249]
set grid
set key left top samplen 1 spacing 0.9 font ',8'
set xlabel 'sinkage z [mm]' offset 0,0.5
set ylabel 'p [kPa]' offset 1.5,0
set title 'SF 0.2, POF 0 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 0 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 1 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 544, n = 0.84'
set title 'SF 0.2, POF -20 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 2 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 3 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 1671, n = 1.01'
set title 'SF 0.2, POF -40 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 4 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 5 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 1816, n = 1.03'
set title 'SF 0.2, POF -60 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 6 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 7 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 1119, n = 0.66'
set title 'SF 0.4, POF 0 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 8 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 9 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 1579, n = 0.87'
set title 'SF 0.4, POF -20 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 10 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 11 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 1285, n = 0.72'
set title 'SF 0.4, POF -40 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 12 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 13 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 2106, n = 0.86'
set title 'SF 0.4, POF -60 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 14 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 15 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 1844, n = 0.76'
set title 'SF 0.6, POF 0 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 16 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 17 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 2812, n = 1.21'
set title 'SF 0.6, POF -20 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 18 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 19 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 2059, n = 0.84'
set title 'SF 0.6, POF -40 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 20 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 21 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 1753, n = 0.80'
set title 'SF 0.6, POF -60 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 22 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 23 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 1890, n = 0.79'
set title 'SF 0.8, POF 0 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 24 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 25 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 2847, n = 1.15'
set title 'SF 0.8, POF -20 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 26 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 27 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 3762, n = 1.21'
set title 'SF 0.8, POF -40 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 28 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 29 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 2289, n = 0.89'
set title 'SF 0.8, POF -60 N' noenhanced
plot 'docs/reproduction/figure-11.dat' index 30 using 1:2 with points pt 7 ps 0.35 lc rgb '#1f77b4' title 'DEM', \
     'docs/reproduction/figure-11.dat' index 31 using 1:2 with lines lw 2 lc rgb '#d62728' title 'k = 1816, n = 0.77'
unset multiplot
