//! Vector kernels for `exp`, `ln` and `pow` over `[f64; N]`.
//!
//! Each function is written once as straight-line `f64` code on one lane (plain arithmetic,
//! `mul_add`, integer manipulation of the bits through `to_bits`/`from_bits`, polynomials, and
//! selects instead of branches) and applied to every lane by a loop that LLVM vectorises. A lane
//! loop first runs a fast path on every lane (positive normal `x`, normal results: no selects)
//! and only if some lane is outside its domain the complete branch-free function on every lane
//! (the same arithmetic, so the same bits on the other lanes). Every operation is a correctly
//! rounded IEEE operation, `fma` included (`f64::mul_add`: the FMA instruction inside the
//! AVX2 + FMA and AVX-512 variants that [`exp`], [`ln`] and [`pow`] pick at run time, the C
//! library's correctly rounded `fma` in the portable variant), so a lane's result is the same
//! whatever the width of the array, the position of the lane, the variant and the CPU.
//!
//! Methods and error bounds (ulp = unit in the last place; measured against glibc over 10^6
//! random arguments per range in the tests of this module, `random_accuracy_against_glibc`);
//! the algorithm is that of ARM's optimized-routines / glibc ≥ 2.28 `pow`, tables recomputed:
//!
//! * `ln_core` / [`ln_1`]: `x = 2^k · z`, `z ∈ [OFF, 2·OFF)`, `OFF ≈ 0.7057` (subnormals rescaled
//!   by 2^52 first); `z` falls in one of 128 subintervals `j`, with a tabulated `1/c` of 8
//!   significant bits (so `r = z/c − 1` is one exact FMA, `|r| < 2^-7.4`) and `ln c` in
//!   double-double (a head that is a multiple of 2^-43, so `k·ln2_hi + ln c` is exact; tables
//!   computed with 200-bit arithmetic). `ln(1+r) = r − r²/2 + r³·Q(r)` (Taylor to `r¹⁰`),
//!   summed in double-double with FMA error terms: relative error ~2^-68 (the two subintervals
//!   around 1 use `c = 1`: no cancellation near `x = 1`). Max 1 ulp from glibc.
//! * `exp_core` / [`exp_1`]: `x = (128·m + j)·ln2/128 + r` (`k` by one FMA with the 1.5·2^52
//!   shift, Cody–Waite with a two-part constant, `|r| ≤ 2^-8.5`), `e^x = 2^m · 2^(j/128) · e^r`
//!   with `2^(j/128)` tabulated as head + relative tail and `e^r − 1` to `r⁵/5!`, one final FMA;
//!   `2^m` added to the exponent bits for normal results, otherwise applied as two exact
//!   factors so that overflow, gradual underflow and underflow to 0 are rounded by the hardware.
//!   Max 1 ulp from glibc over `[-745, 710]`.
//! * [`pow_1`]: `|x|^y = exp(y · ln|x|)` with `ln|x|` in double-double, the product in
//!   double-double (FMA error term) and `exp_core` of the double-double. Max 1 ulp from glibc
//!   over the model's ranges (`x ∈ (0, 10^4]`, `y ∈ [−3, 3]`), negative `x` with integer `y`,
//!   and `|y ln x| ≤ 745`. The special cases follow C99 Annex F / glibc exactly (tested against
//!   `f64::powf` for every pair of special values): `pow(x, ±0) = 1` for every `x` (NaN too),
//!   `pow(x, 1) = x` exactly,
//!   `pow(1, y) = 1` for every `y` (NaN too), NaN otherwise propagates, `pow(±0, y)` = ±0 / ±∞
//!   (sign for odd integer `y`), `pow(x<0, non-integer y) = NaN`, `pow(x<0, integer y) =
//!   ±|x|^y`, `pow(−1, ±∞) = 1`, `pow(x, ±∞)` and `pow(±∞, y)` as IEEE, overflow to ±∞ and
//!   underflow to ±0 or subnormals.
//! * [`exp_1`] of NaN is NaN, of +∞ is +∞, of −∞ is +0; [`ln_1`] of 0 is −∞, of negative `x` or
//!   NaN is NaN, of +∞ is +∞.
//!
//! `sin`, `cos`, `acos`, `atan` have no vector kernel (the model calls them a few times per
//! month, not per cohort); [`crate::Vector`] calls the C library per lane for those, which is
//! still one kernel for every lane.

#![allow(clippy::needless_range_loop, clippy::excessive_precision, clippy::approx_constant)] // tables are data
#![allow(clippy::neg_cmp_op_on_partial_ord, clippy::manual_range_contains)] // `!(a <= b)` is true for NaN on purpose

use std::cell::Cell;
use threepg_core::real::Block;

const SHIFT: f64 = 6755399441055744.0; // 1.5 · 2^52: adding it rounds to an integer
const TWO52: f64 = 4503599627370496.0;
const TWO53: f64 = 9007199254740992.0;
/// Subinterval boundaries of `ln`: `z ∈ [OFF, 2·OFF)`, `OFF ≈ 0.70572` (as in ARM's / glibc's `pow`).
const OFF: u64 = 0x3fe6955500000000;
const LN2_HI: f64 = 0.6931471805598903; // ln 2 to 42 bits: k · LN2_HI is exact for |k| < 2^11
const LN2_LO: f64 = 5.497923018708371e-14;
const INV_LN2_N: f64 = 184.6649652337873; // 128 / ln 2
const LN2_HI_N: f64 = 0.0054152123482253955; // ln 2 / 128 to 35 bits
const LN2_LO_N: f64 = -1.0082281460997769e-13;

/// `1/c` of subinterval `j` (8 significant bits, so that `z · (1/c) − 1` is exact: one FMA).
static LOG_INVC: [f64; 128] = [
    1.4140625, 1.40625, 1.3984375, 1.390625, 1.3828125, 1.375, 1.3671875, 1.359375, 1.3515625, 1.34375, 1.3359375,
    1.3359375, 1.328125, 1.3203125, 1.3125, 1.3046875, 1.296875, 1.2890625, 1.2890625, 1.28125, 1.2734375, 1.265625,
    1.2578125, 1.25, 1.25, 1.2421875, 1.234375, 1.2265625, 1.2265625, 1.21875, 1.2109375, 1.203125, 1.203125,
    1.1953125, 1.1875, 1.1875, 1.1796875, 1.171875, 1.171875, 1.1640625, 1.15625, 1.1484375, 1.1484375, 1.140625,
    1.140625, 1.1328125, 1.125, 1.125, 1.1171875, 1.109375, 1.109375, 1.1015625, 1.1015625, 1.09375, 1.0859375,
    1.0859375, 1.078125, 1.078125, 1.0703125, 1.0625, 1.0625, 1.0546875, 1.0546875, 1.046875, 1.046875, 1.0390625,
    1.0390625, 1.03125, 1.03125, 1.0234375, 1.015625, 1.015625, 1.0078125, 1.0078125, 1.0, 1.0, 0.9921875, 0.984375,
    0.9765625, 0.96875, 0.9609375, 0.953125, 0.9453125, 0.94140625, 0.93359375, 0.92578125, 0.91796875, 0.9140625,
    0.90625, 0.8984375, 0.89453125, 0.88671875, 0.8828125, 0.875, 0.87109375, 0.86328125, 0.859375, 0.8515625,
    0.84765625, 0.83984375, 0.8359375, 0.83203125, 0.82421875, 0.8203125, 0.8125, 0.80859375, 0.8046875, 0.80078125,
    0.79296875, 0.7890625, 0.78515625, 0.78125, 0.7734375, 0.76953125, 0.765625, 0.76171875, 0.7578125, 0.75390625,
    0.74609375, 0.7421875, 0.73828125, 0.734375, 0.73046875, 0.7265625, 0.72265625, 0.71875, 0.71484375, 0.7109375,
];
/// `ln c` rounded to a multiple of 2^-43 (so that `k · LN2_HI + ln c` is exact).
static LOG_LOGC: [f64; 128] = [
    -0.3464667673462145,
    -0.34092658697056777,
    -0.3353555419211034,
    -0.3297532863724655,
    -0.32411946865420305,
    -0.31845373111855224,
    -0.31275571000389846,
    -0.3070250352949415,
    -0.3012613305781997,
    -0.2954642128938758,
    -0.28963329258306203,
    -0.28963329258306203,
    -0.28376817313062475,
    -0.27786845100342816,
    -0.2719337154836694,
    -0.2659635484970977,
    -0.25995752443691345,
    -0.25391520998095984,
    -0.25391520998095984,
    -0.2478361639045943,
    -0.2417199368871934,
    -0.23556607131274632,
    -0.22937410106487732,
    -0.22314355131425145,
    -0.22314355131425145,
    -0.21687393830063684,
    -0.21056476910735,
    -0.2042155414286526,
    -0.2042155414286526,
    -0.19782574332987224,
    -0.19139485299967873,
    -0.18492233849406148,
    -0.18492233849406148,
    -0.1784076574728033,
    -0.17185025692663203,
    -0.17185025692663203,
    -0.1652495728952772,
    -0.15860503017665906,
    -0.15860503017665906,
    -0.15191604202584585,
    -0.1451820098444614,
    -0.13840232285906495,
    -0.13840232285906495,
    -0.131576357788731,
    -0.131576357788731,
    -0.12470347850091912,
    -0.11778303565643,
    -0.11778303565643,
    -0.11081436634026431,
    -0.10379679368168127,
    -0.10379679368168127,
    -0.09672962645856842,
    -0.09672962645856842,
    -0.089612158689647,
    -0.08244366921110213,
    -0.08244366921110213,
    -0.07522342123763792,
    -0.07522342123763792,
    -0.06795066190852594,
    -0.06062462181648698,
    -0.06062462181648698,
    -0.053244514518837605,
    -0.053244514518837605,
    -0.045809536031242715,
    -0.045809536031242715,
    -0.038318864302141264,
    -0.038318864302141264,
    -0.03077165866670839,
    -0.03077165866670839,
    -0.023167059281490765,
    -0.015504186535963527,
    -0.015504186535963527,
    -0.0077821404420319595,
    -0.0077821404420319595,
    0.0,
    0.0,
    0.007843177461040796,
    0.01574835696817445,
    0.023716526617363343,
    0.03174869831457272,
    0.039845908547249564,
    0.048009219186383234,
    0.056239718322899535,
    0.06038051098892083,
    0.06871389254808946,
    0.07711730334438016,
    0.08559193033545398,
    0.08985632912185793,
    0.09844007281321865,
    0.10709813555638448,
    0.11145544092528326,
    0.12022742699821265,
    0.12464244520731427,
    0.13353139262449076,
    0.13800567301939282,
    0.14701474296180095,
    0.15154989812720032,
    0.16068238169043525,
    0.16528009093906348,
    0.17453941635187675,
    0.17920142945774842,
    0.18388527877016259,
    0.1933193110035063,
    0.19806991376208316,
    0.20763936477828793,
    0.21245865121420593,
    0.21730127569003344,
    0.22216746534115828,
    0.2319714654378231,
    0.2369097470783572,
    0.24187253642048745,
    0.2468600779315011,
    0.2569104137850218,
    0.26197371574153294,
    0.2670627852490952,
    0.27217788591576664,
    0.27731928541618345,
    0.28248725557466514,
    0.29290401643288533,
    0.29815337231912054,
    0.3034304294199046,
    0.30873548164959175,
    0.3140688276249648,
    0.31943077076641657,
    0.3248216194012912,
    0.33024168687052224,
    0.3356912916381134,
    0.3411707574027787,
];
/// `ln c − LOG_LOGC[j]` rounded to `f64` (the double-double `ln c` to ~2^-97 absolute).
static LOG_LOGC_LO: [f64; 128] = [
    5.929407345889625e-15,
    -2.544157440035963e-14,
    -3.443525940775045e-14,
    -2.500123826022799e-15,
    -8.929337133850617e-15,
    1.7625431312172662e-14,
    1.5688303180062087e-15,
    2.9655274673691784e-14,
    3.7923164802093147e-14,
    3.993416384387844e-14,
    1.9352855826489123e-14,
    1.9352855826489123e-14,
    -1.9852665484979036e-14,
    -2.814323765595281e-14,
    2.7643769993528702e-14,
    -4.025092402293806e-14,
    -1.2621729398885316e-14,
    -3.600176732637335e-15,
    -3.600176732637335e-15,
    1.3029797173308663e-14,
    4.8230289429940886e-14,
    -2.0592242769647135e-14,
    3.149265065191484e-14,
    4.169796584527195e-14,
    4.169796584527195e-14,
    2.2477465222466186e-14,
    3.6507188831790577e-16,
    -3.827767260205414e-14,
    -3.827767260205414e-14,
    -4.7641388950792196e-14,
    4.9278276214647115e-14,
    4.9485167661250996e-14,
    4.9485167661250996e-14,
    -1.5003333854266542e-14,
    -2.7194441649495324e-14,
    -2.7194441649495324e-14,
    -2.99659267292569e-14,
    2.0472357800461955e-14,
    2.0472357800461955e-14,
    3.879296723063646e-15,
    -3.6506824353335045e-14,
    -5.4183331379008994e-14,
    -5.4183331379008994e-14,
    1.1729485484531301e-14,
    1.1729485484531301e-14,
    -3.811763084710266e-14,
    4.654729747598445e-14,
    4.654729747598445e-14,
    -2.5799991283069902e-14,
    3.7700471749674615e-14,
    3.7700471749674615e-14,
    1.7306161136093256e-14,
    1.7306161136093256e-14,
    -4.012913552726574e-14,
    2.7541708360737882e-14,
    2.7541708360737882e-14,
    5.0396178134370583e-14,
    5.0396178134370583e-14,
    1.8195060030168815e-14,
    5.213620639136504e-14,
    5.213620639136504e-14,
    2.532168943117445e-14,
    2.532168943117445e-14,
    -5.148849572685811e-14,
    -5.148849572685811e-14,
    4.6652946995830086e-15,
    4.6652946995830086e-15,
    -4.529814257790929e-14,
    -4.529814257790929e-14,
    -4.361324067851568e-14,
    -1.7274567499706107e-15,
    -1.7274567499706107e-15,
    -2.298941004620351e-14,
    -2.298941004620351e-14,
    0.0,
    0.0,
    -1.4902732911301337e-14,
    -3.527980389655325e-14,
    -4.730054772033249e-14,
    7.580310369375161e-15,
    -4.9893776716773285e-14,
    -2.262629393030674e-14,
    -2.345674491018699e-14,
    -1.3352588834854848e-14,
    -3.765296820388875e-14,
    5.1128335719851986e-14,
    -5.046674438470119e-14,
    3.1218748807418837e-15,
    3.3871241029241416e-14,
    -1.7376727386423858e-14,
    3.957125899799804e-14,
    -5.2849453521890294e-14,
    -3.767012502308738e-14,
    3.1859736349078334e-14,
    5.0900642926060466e-14,
    8.710783796122478e-15,
    6.157896229122976e-16,
    3.821577743916796e-14,
    3.9440046718453496e-14,
    2.2924522154618074e-14,
    -3.742530094732263e-14,
    -2.5223102140407338e-14,
    -1.0320443688698849e-14,
    1.0634128304268335e-14,
    -4.3425422595242564e-14,
    -1.2527395755711364e-14,
    -5.204008743405884e-14,
    -3.979844515951702e-15,
    -4.7955860343296286e-14,
    5.015686013791602e-16,
    -7.252318953240293e-16,
    2.4688324156011588e-14,
    5.465121253624792e-15,
    4.102651071698446e-14,
    -4.996736502345936e-14,
    4.903580708156347e-14,
    5.089628039500759e-14,
    1.1782016386565151e-14,
    4.727452940514406e-14,
    -4.4204083338755686e-14,
    1.548345993498083e-14,
    2.1522127491642888e-14,
    1.1054030169005386e-14,
    -5.534326352070679e-14,
    -5.351646604259541e-14,
    5.4612144489920215e-14,
    2.8136969901227338e-14,
    -1.156568624616423e-14,
];
/// `2^(j/128)` rounded to `f64`.
static EXP_HI: [f64; 128] = [
    1.0,
    1.0054299011128027,
    1.0108892860517005,
    1.016378314910953,
    1.0218971486541166,
    1.0274459491187637,
    1.0330248790212284,
    1.0386341019613787,
    1.0442737824274138,
    1.0499440858006872,
    1.0556451783605572,
    1.061377227289262,
    1.0671404006768237,
    1.0729348675259756,
    1.0787607977571199,
    1.0846183622133092,
    1.0905077326652577,
    1.0964290818163769,
    1.102382583307841,
    1.1083684117236787,
    1.1143867425958924,
    1.1204377524096067,
    1.1265216186082418,
    1.1326385195987192,
    1.1387886347566916,
    1.1449721444318042,
    1.1511892299529827,
    1.1574400736337511,
    1.1637248587775775,
    1.1700437696832502,
    1.1763969916502812,
    1.182784710984341,
    1.189207115002721,
    1.1956643920398273,
    1.202156731452703,
    1.2086843236265816,
    1.215247359980469,
    1.2218460329727576,
    1.22848053610687,
    1.2351510639369334,
    1.241857812073484,
    1.2486009771892048,
    1.255380757024691,
    1.2621973503942507,
    1.2690509571917332,
    1.275941778396392,
    1.2828700160787783,
    1.2898358734066657,
    1.2968395546510096,
    1.3038812651919358,
    1.3109612115247644,
    1.318079601266064,
    1.3252366431597413,
    1.3324325470831615,
    1.339667524053303,
    1.3469417862329458,
    1.3542555469368927,
    1.3616090206382248,
    1.3690024229745905,
    1.3764359707545302,
    1.383909881963832,
    1.3914243757719262,
    1.3989796725383112,
    1.4065759938190154,
    1.4142135623730951,
    1.4218926021691656,
    1.42961333839197,
    1.4373759974489824,
    1.4451808069770467,
    1.4530279958490526,
    1.460917794180647,
    1.4688504333369818,
    1.4768261459394993,
    1.4848451658727524,
    1.4929077282912648,
    1.5010140696264256,
    1.5091644275934228,
    1.5173590411982147,
    1.5255981507445384,
    1.533881997840956,
    1.5422108254079407,
    1.550584877685,
    1.559004400237837,
    1.567469639965553,
    1.5759808451078865,
    1.5845382652524937,
    1.593142151342267,
    1.6017927556826934,
    1.6104903319492543,
    1.6192351351948637,
    1.6280274218573478,
    1.6368674497669644,
    1.645755478153965,
    1.6546917676561943,
    1.6636765803267364,
    1.6727101796415966,
    1.681792830507429,
    1.6909247992693053,
    1.7001063537185235,
    1.709337763100463,
    1.718619298122478,
    1.7279512309618377,
    1.7373338352737062,
    1.746767386199169,
    1.7562521603732995,
    1.7657884359332727,
    1.7753764925265212,
    1.785016611318935,
    1.7947090750031072,
    1.804454167806624,
    1.8142521755003989,
    1.8241033854070534,
    1.8340080864093424,
    1.843966568958626,
    1.8539791250833855,
    1.864046048397789,
    1.8741676341103,
    1.8843441790323345,
    1.8945759815869656,
    1.9048633418176741,
    1.9152065613971474,
    1.925605943636125,
    1.9360617934922943,
    1.9465744175792332,
    1.9571441241754002,
    1.9677712232331759,
    1.978456026387951,
    1.9891988469672663,
];
/// `(2^(j/128) − EXP_HI[j]) / EXP_HI[j]` rounded to `f64`.
static EXP_TAIL: [f64; 128] = [
    0.0,
    9.447885451727066e-17,
    -1.507066976926039e-17,
    -5.679155082825012e-17,
    4.9997448722726326e-17,
    -4.823683599994895e-17,
    7.357846871247418e-18,
    5.773230223741951e-17,
    8.189317638195515e-17,
    5.326891139980878e-17,
    1.6665881442326747e-18,
    -1.128113245461828e-17,
    -7.402825309426177e-17,
    -3.578659767309563e-18,
    -6.170654745608695e-17,
    2.919139999949279e-17,
    -2.7939114859515733e-17,
    -5.399285355184285e-17,
    4.776959425256223e-17,
    -7.927701432338473e-17,
    9.341710609905046e-17,
    -5.534520675707472e-17,
    4.585670326662351e-17,
    2.8582430411116143e-17,
    7.826573258636076e-17,
    4.053626906769216e-17,
    2.823784425951061e-17,
    -7.882802262487991e-17,
    3.2904726646008416e-17,
    -1.5792094703347882e-18,
    4.721368121170128e-17,
    1.3045277096919659e-17,
    3.3484623336251524e-17,
    3.8611199774925664e-17,
    5.527550048505249e-17,
    -3.927184172445234e-17,
    -6.346552106729483e-17,
    -8.684417614865944e-17,
    -1.5456342819397733e-17,
    -8.70763476495455e-17,
    3.750854201303127e-17,
    -6.616854503526488e-17,
    -5.346099009198751e-18,
    -2.443726321015018e-17,
    2.1023049675215714e-18,
    7.771067937501065e-17,
    1.3357510088834541e-17,
    6.938291696959204e-17,
    1.9572585293112036e-17,
    6.632256961675804e-17,
    -5.478069123926778e-17,
    -4.140839310392624e-17,
    -2.1571477251208752e-17,
    -3.8287766552120535e-17,
    6.663804589232195e-17,
    2.3936187400285282e-17,
    5.68648095791174e-17,
    1.1264523354521684e-18,
    7.007875046906994e-17,
    -5.0119214278381254e-17,
    -4.8923067513522756e-17,
    -3.5260089953269434e-17,
    -6.872303720902018e-17,
    5.001446664133532e-18,
    -6.835808657661922e-17,
    -1.1307344092910212e-17,
    -8.416011634717156e-18,
    -2.9247977035436566e-17,
    -2.092304381843353e-17,
    -3.9778645875427124e-17,
    -3.833464968654295e-17,
    5.763611164480894e-17,
    -2.3591094770850053e-17,
    7.260074661098575e-17,
    9.50689710108796e-18,
    -4.272956133839906e-17,
    -6.735219232374683e-17,
    -2.8396044410430936e-17,
    -7.226635472101257e-17,
    5.786121003395918e-17,
    5.1548301170786783e-17,
    -9.416257568878152e-18,
    2.4253985766689806e-17,
    -6.604314051707707e-17,
    -6.432131775424189e-18,
    -1.2204007601863921e-17,
    -6.336161863401293e-17,
    -3.7800879246373815e-17,
    1.5341410053603723e-17,
    1.2932855580427452e-17,
    -4.123367330661149e-17,
    4.703083974463456e-17,
    -6.152602891550265e-17,
    5.827849326195279e-17,
    3.540948262646183e-17,
    -3.2741571320938764e-17,
    4.875160526227062e-17,
    -5.718569790077838e-17,
    -4.719539664590972e-18,
    -5.773451958805706e-17,
    -1.0772487078934056e-17,
    -6.221808618533911e-17,
    1.821405440362259e-17,
    -6.155536546227639e-17,
    1.685487290628973e-17,
    5.3581249177694816e-17,
    3.621615935336894e-17,
    8.588379527574144e-18,
    1.01562190116415e-17,
    -2.869134889187244e-17,
    -5.495118966122005e-17,
    -5.56965572431627e-17,
    1.790126907604513e-17,
    -3.2211766346200164e-17,
    5.265370768556274e-17,
    3.5089866402403033e-17,
    -3.266924100901318e-17,
    -4.3657593008079375e-17,
    1.7963932659833022e-17,
    3.4300925275214166e-17,
    -5.545065618639427e-17,
    -5.149009745457733e-17,
    5.336805878514151e-17,
    3.498978661192973e-17,
    4.5784915277060095e-17,
    -5.241934575393899e-17,
    2.0414278897578303e-17,
    4.124842848606488e-18,
];

#[inline(always)]
fn sel(c: bool, a: f64, b: f64) -> f64 {
    if c {
        a
    } else {
        b
    }
}

/// `a · b + c` with one rounding. The CPU's FMA instruction inside the FMA variants below
/// (`#[target_feature]`), the C library's correctly rounded `fma` elsewhere: the same bits.
#[inline(always)]
fn fma(a: f64, b: f64, c: f64) -> f64 {
    a.mul_add(b, c)
}

/// `e^(hi + lo)` for `hi ∈ [−750, 711]` (and NaN) and a double-double tail `|lo| ≤ 2^-40 · |hi|`
/// or so; see the module docs. With `normal` (the caller knows `hi ∈ [−708, 709]`: a normal
/// result) `2^m` is added to the exponent bits; otherwise it is applied as two exact factors, so
/// that overflow, gradual underflow and underflow to 0 are rounded by the hardware. Same bits
/// either way where both apply.
#[inline(always)]
fn exp_core(h: f64, l: f64, normal: bool) -> f64 {
    // h = k·ln2/128 + r, k = 128·m + j, |r| ≤ ln2/256 + ε
    let kk = fma(h, INV_LN2_N, SHIFT);
    let kf = kk - SHIFT;
    let k = kk.to_bits().wrapping_sub(SHIFT.to_bits()) as i64; // k as two's complement
    let j = (k & 127) as usize;
    let m = k >> 7; // ⌊k / 128⌋
    let r = fma(kf, -LN2_LO_N, fma(kf, -LN2_HI_N, h)) + l;
    // e^r − 1 to r⁵/5! (truncation < 2^-60 relative)
    let r2 = r * r;
    let p = fma(r2, fma(r, 1.0 / 120.0, 1.0 / 24.0), fma(r, 1.0 / 6.0, 0.5));
    let t = fma(r2, p, EXP_TAIL[j] + r);
    if normal {
        let scale = f64::from_bits(EXP_HI[j].to_bits().wrapping_add((m as u64) << 52));
        fma(scale, t, scale)
    } else {
        // 2^m1 folded into the table value exactly (m1 = m clamped to the normal exponents),
        // 2^(m − m1) (1 but near overflow/underflow) applied last
        let m1 = m.clamp(-1022, 1023);
        let m2 = m - m1; // ∈ [−61, 3]
        let scale = EXP_HI[j] * f64::from_bits(((m1 + 1023) as u64) << 52);
        let s2 = f64::from_bits(((m2 + 1023) as u64) << 52);
        fma(scale, t, scale) * s2
    }
}

/// `e^(hi + lo)` for any `hi` (clamped to `[−750, 711]`).
#[inline(always)]
fn exp_dd(hi: f64, lo: f64) -> f64 {
    let over = hi > 711.0;
    let under = hi < -750.0;
    let h = sel(over, 711.0, sel(under, -750.0, hi)); // NaN stays NaN
    let l = sel(over | under, 0.0, lo);
    exp_core(h, l, false)
}

/// `exp_core` applies with `normal = true`.
#[inline(always)]
fn exp_normal(h: f64) -> bool {
    (h >= -708.0) & (h <= 709.0)
}

/// `ln x` as a double-double `(hi, lo)`, relative error < ~2^-68, for finite `x > 0` (other
/// arguments give unspecified values: the callers select the special cases); `normal`: the
/// caller knows that `x` is a positive normal number (no rescaling of subnormals).
#[inline(always)]
fn ln_core(x: f64, normal: bool) -> (f64, f64) {
    let sub = !normal & (x < f64::MIN_POSITIVE);
    let xs = if normal { x } else { sel(sub, x * TWO52, x) };
    let ix = xs.to_bits();
    // x = 2^k · z, z ∈ [OFF, 2·OFF), in subinterval j of 128
    let tmp = ix.wrapping_sub(OFF);
    let k = (tmp as i64) >> 52;
    let j = ((tmp >> 45) & 127) as usize;
    let z = f64::from_bits(ix.wrapping_sub(tmp & (0xfff << 52)));
    let kf = f64::from_bits(SHIFT.to_bits().wrapping_add(k as u64)) - SHIFT;
    let e = if normal { kf } else { kf - sel(sub, 52.0, 0.0) };
    let r = fma(z, LOG_INVC[j], -1.0); // exact, |r| < 2^-7.4
                                       // e·ln2 + ln c + r + (ln(1 + r) − r)
    let t1 = fma(e, LN2_HI, LOG_LOGC[j]); // exact
    let t2 = t1 + r;
    let lo1 = fma(e, LN2_LO, LOG_LOGC_LO[j]);
    let lo2 = t1 - t2 + r; // exact (|t1| ≥ |r| or t1 = 0)
    let ar = -0.5 * r;
    let ar2 = r * ar;
    let ar3 = r * ar2;
    let hi = t2 + ar2;
    let lo3 = fma(ar, r, -ar2);
    let lo4 = t2 - hi + ar2;
    // ln(1 + r) − r + r²/2 to r¹⁰ (Taylor, truncation < 2^-77)
    let q = fma(ar2, fma(r, -1.6, 16.0 / 9.0), r - 8.0 / 7.0);
    let q = fma(ar2, q, fma(r, -2.0 / 3.0, 0.8));
    let q = fma(ar2, q, fma(r, 0.5, -2.0 / 3.0));
    let lo = ((lo1 + lo2) + lo3) + fma(ar3, q, lo4);
    let y = hi + lo;
    (y, hi - y + lo)
}

/// `x` is a positive normal number.
#[inline(always)]
fn ln_normal(x: f64) -> bool {
    (x >= f64::MIN_POSITIVE) & (x <= f64::MAX)
}

/// `x^y` for a positive normal `x` and `y·ln x` of a normal result: `(x^y, whether that holds)`.
#[inline(always)]
fn pow_fast(x: f64, y: f64) -> (f64, bool) {
    let (lh, ll) = ln_core(x, true);
    let p = y * lh;
    let pe = fma(y, lh, -p) + y * ll;
    // x^1 = x exactly, as in the C library (and as `Lanes::powf`'s shortcut for y ≡ 1)
    (sel(y == 1.0, x, exp_core(p, pe, true)), ln_normal(x) & exp_normal(p))
}

/// `e^x` on one lane (see the module docs).
#[inline(always)]
pub fn exp_1(x: f64) -> f64 {
    exp_dd(x, 0.0)
}

/// `ln x` on one lane (see the module docs).
#[inline(always)]
pub fn ln_1(x: f64) -> f64 {
    let (h, _) = ln_core(x, false);
    let r = sel(x == f64::INFINITY, x, h);
    let r = sel(x == 0.0, f64::NEG_INFINITY, r);
    sel((x < 0.0) | x.is_nan(), f64::NAN, r)
}

/// `x^y` on one lane (see the module docs).
#[inline(always)]
pub fn pow_1(x: f64, y: f64) -> f64 {
    let ax = x.abs();
    let (lh, ll) = ln_core(ax, false);
    let p = y * lh;
    let pe = fma(y, lh, -p) + y * ll;
    // |y ln x| > 1000: the result is 0 or ∞ and the error term may be NaN (∞ − ∞)
    let far = !(p.abs() <= 1000.0);
    let r = exp_dd(p, sel(far, 0.0, pe));
    // y integer? odd?
    let ay = y.abs();
    let big = ay >= TWO52;
    let is_int = big | ((ay + TWO52) - TWO52 == ay);
    let half = 0.5 * ay;
    let odd = is_int & (ay < TWO53) & ((half + TWO52) - TWO52 != half);
    let neg = (x.to_bits() >> 63) != 0;
    let ypos = y > 0.0;
    let r = sel(ax == 0.0, sel(ypos, 0.0, f64::INFINITY), r);
    let r = sel(ax == f64::INFINITY, sel(ypos, f64::INFINITY, 0.0), r);
    let r = sel(ay == f64::INFINITY, sel((ax > 1.0) == ypos, f64::INFINITY, 0.0), r);
    let r = sel(ax == 1.0, 1.0, r); // |±1|^y = 1 exactly (y = ±∞ and huge y included)
    let r = sel(neg & odd, -r, r);
    let r = sel((x < 0.0) & (x > f64::NEG_INFINITY) & !is_int, f64::NAN, r);
    let r = sel(x.is_nan() | y.is_nan(), x + y, r);
    let r = sel(y == 1.0, x, r);
    sel((y == 0.0) | (x == 1.0), 1.0, r)
}

// The lane loops: the fast path on every lane (vectorised, no selects), and only if some lane
// is outside the fast path's domain the complete branch-free function on every lane (the same
// bits on the lanes inside the domain: the fast path is the same arithmetic).

#[inline(always)]
fn exp_n<const N: usize>(x: &[f64; N]) -> [f64; N] {
    let mut r = [0.0; N];
    let mut ok = true;
    for i in 0..N {
        r[i] = exp_core(x[i], 0.0, true);
        ok &= exp_normal(x[i]);
    }
    if !ok {
        for i in 0..N {
            r[i] = exp_1(x[i]);
        }
    }
    r
}

#[inline(always)]
fn ln_n<const N: usize>(x: &[f64; N]) -> [f64; N] {
    let mut r = [0.0; N];
    let mut ok = true;
    for i in 0..N {
        r[i] = ln_core(x[i], true).0;
        ok &= ln_normal(x[i]);
    }
    if !ok {
        for i in 0..N {
            r[i] = ln_1(x[i]);
        }
    }
    r
}

#[inline(always)]
fn pow_n<const N: usize>(x: &[f64; N], y: &[f64; N]) -> [f64; N] {
    let mut r = [0.0; N];
    let mut ok = true;
    for i in 0..N {
        let (v, o) = pow_fast(x[i], y[i]);
        r[i] = v;
        ok &= o;
    }
    if !ok {
        for i in 0..N {
            r[i] = pow_1(x[i], y[i]);
        }
    }
    r
}

/// The instruction-set variant of the vector kernels and of the model's hot blocks, chosen at
/// run time (the results are the same), narrowest first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Isa {
    /// The default target's instruction set (SSE2 on x86-64), software `fma`.
    Portable,
    /// AVX2 + FMA.
    Avx2,
    /// AVX-512F/VL/DQ + FMA.
    Avx512,
}

thread_local! {
    /// The variant of the batch running on this thread ([`crate::BatchOptions::isa`]), `None`
    /// for the CPU's widest. Set only by [`scoped`] for the duration of a batch's task, so one
    /// caller's choice never reaches another's runs.
    static CHOSEN: Cell<Option<Isa>> = const { Cell::new(None) };
}

/// The variant in use on this thread: the one of the running batch, else the widest this CPU
/// has ([`detected`]).
#[inline(always)]
pub fn isa() -> Isa {
    CHOSEN.with(Cell::get).unwrap_or_else(detected)
}

/// Checks that this CPU has the instructions of `variant`.
pub fn check(variant: Isa) -> Result<(), crate::BatchError> {
    let widest = detected();
    if variant > widest {
        return Err(crate::BatchError::Isa { requested: variant, widest });
    }
    Ok(())
}

/// Runs `f` with `variant` (`None`: the CPU's widest) as this thread's variant, and restores
/// the previous one afterwards, also when `f` panics. The variant must have been [`check`]ed.
pub(crate) fn scoped<T>(variant: Option<Isa>, f: impl FnOnce() -> T) -> T {
    struct Restore(Option<Isa>);
    impl Drop for Restore {
        fn drop(&mut self) {
            CHOSEN.with(|c| c.set(self.0));
        }
    }
    let _restore = Restore(CHOSEN.with(|c| c.replace(variant)));
    f()
}

/// The widest variant this CPU runs.
#[inline(always)]
pub fn detected() -> Isa {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        if has!("avx512f") && has!("avx512vl") && has!("avx512dq") && has!("fma") && has!("avx2") {
            return Isa::Avx512;
        }
        if has!("avx2") && has!("fma") {
            return Isa::Avx2;
        }
    }
    Isa::Portable
}

/// Runs `block` in a function compiled for the variant [`isa`] picks, so that what it inlines
/// (the model's hot blocks, see `Real::vectorized`) is compiled for it too.
#[inline(always)]
pub fn with_isa<B: Block>(block: B) -> B::Output {
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2,fma")]
        unsafe fn avx512<B: Block>(block: B) -> B::Output {
            block.run()
        }
        #[target_feature(enable = "avx2,fma")]
        unsafe fn avx2<B: Block>(block: B) -> B::Output {
            block.run()
        }
        // SAFETY: the CPU has the features of the variant (`detected`, or checked by `check` before `scoped` set it)
        match isa() {
            Isa::Avx512 => return unsafe { avx512(block) },
            Isa::Avx2 => return unsafe { avx2(block) },
            Isa::Portable => {}
        }
    }
    block.run()
}

/// The compiled variants of each lane loop, its run-time dispatch and its by-variant entry point.
///
/// Variants: the portable one (the default target's instruction set; `mul_add` is then the C
/// library's correctly rounded `fma`) and, on x86-64, one for AVX2 + FMA and one for AVX-512F
/// (+ VL/DQ) chosen at run time. All compute the same bits: every operation is a correctly
/// rounded IEEE operation (`+ − × fma`, explicit; Rust never contracts `a * b + c`).
macro_rules! kernels {
    ($($(#[$doc:meta])* $name:ident = $lanes:ident($($a:ident),+);)+) => {
        mod variants {
            $(pub mod $name {
                use crate::kernels::*;
                #[inline(never)]
                pub fn portable<const N: usize>($($a: &[f64; N]),+) -> [f64; N] {
                    $lanes($($a),+)
                }
                #[cfg(target_arch = "x86_64")]
                #[target_feature(enable = "avx2,fma")]
                pub unsafe fn avx2<const N: usize>($($a: &[f64; N]),+) -> [f64; N] {
                    $lanes($($a),+)
                }
                #[cfg(target_arch = "x86_64")]
                #[target_feature(enable = "avx512f,avx512vl,avx512dq,avx2,fma")]
                pub unsafe fn avx512<const N: usize>($($a: &[f64; N]),+) -> [f64; N] {
                    $lanes($($a),+)
                }
            })+
        }

        $($(#[$doc])*
        #[inline]
        pub fn $name<const N: usize>($($a: &[f64; N]),+) -> [f64; N] {
            // SAFETY: the CPU has the features of the variant (`detected`, or checked by `check` before `scoped` set it)
            #[cfg(target_arch = "x86_64")]
            match isa() {
                Isa::Avx512 => return unsafe { variants::$name::avx512($($a),+) },
                Isa::Avx2 => return unsafe { variants::$name::avx2($($a),+) },
                Isa::Portable => {}
            }
            variants::$name::portable($($a),+)
        })+

        /// Each compiled variant explicitly (for tests and benchmarks of the dispatch): `None`
        /// where the CPU lacks its features.
        pub mod by_isa {
            use super::{detected, variants, Isa};
            $(#[doc = concat!("`", stringify!($name), "` computed by `variant`; `None` where the CPU lacks")]
            #[doc = "its features."]
            pub fn $name<const N: usize>(variant: Isa, $($a: &[f64; N]),+) -> Option<[f64; N]> {
                // SAFETY: the CPU has the features of the variant (checked against `detected`)
                match (variant, detected()) {
                    (Isa::Portable, _) => Some(variants::$name::portable($($a),+)),
                    #[cfg(target_arch = "x86_64")]
                    (Isa::Avx2, Isa::Avx2 | Isa::Avx512) => Some(unsafe { variants::$name::avx2($($a),+) }),
                    #[cfg(target_arch = "x86_64")]
                    (Isa::Avx512, Isa::Avx512) => Some(unsafe { variants::$name::avx512($($a),+) }),
                    _ => None,
                }
            })+
        }
    };
}

kernels! {
    /// `e^x` lane-wise.
    exp = exp_n(x);
    /// `ln x` lane-wise.
    ln = ln_n(x);
    /// `x^y` lane-wise, C `pow` semantics.
    pow = pow_n(x, y);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Distance in ulps between two finite values (or 0 if both are the same NaN/inf class).
    fn ulps(a: f64, b: f64) -> u64 {
        if a.is_nan() && b.is_nan() {
            return 0;
        }
        if a == b {
            return 0;
        }
        let key = |x: f64| {
            let i = x.to_bits() as i64;
            if i < 0 {
                i64::MIN.wrapping_sub(i)
            } else {
                i
            }
        };
        key(a).wrapping_sub(key(b)).unsigned_abs()
    }

    fn same_class_and_value(a: f64, b: f64) -> bool {
        (a.is_nan() && b.is_nan()) || a.to_bits() == b.to_bits()
    }

    fn rng(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = *seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 53) as f64
    }

    const SPECIALS: [f64; 24] = [
        0.0,
        -0.0,
        1.0,
        -1.0,
        0.5,
        -0.5,
        2.0,
        -2.0,
        3.0,
        -3.0,
        2.5,
        -2.5,
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::NAN,
        f64::MIN_POSITIVE,
        5e-324,
        -5e-324,
        f64::MAX,
        -f64::MAX,
        1e-310,
        1.0 + f64::EPSILON,
        1.0 - f64::EPSILON / 2.0,
        9007199254740993.0,
    ];

    #[test]
    fn pow_special_cases_equal_glibc() {
        let mut ys = SPECIALS.to_vec();
        ys.extend([
            9007199254740992.0,
            4503599627370497.0,
            -4503599627370497.0,
            1e300,
            -1e300,
            0.1,
            -0.1,
            1e-300,
            1075.0,
            -1075.0,
            1024.0,
        ]);
        let mut xs = SPECIALS.to_vec();
        xs.extend([10.0, -10.0, 0.1, 1e300, 1e-300, -1e-300, 1.5, -1.5]);
        let mut bad = Vec::new();
        for &x in &xs {
            for &y in &ys {
                let (g, w) = (pow_1(x, y), x.powf(y));
                let ok = if w.is_finite() && w != 0.0 && g.is_finite() {
                    ulps(g, w) <= 1 && g.signum() == w.signum()
                } else {
                    same_class_and_value(g, w)
                };
                if !ok {
                    bad.push(format!("pow({x:e}, {y:e}) = {g:e}, glibc {w:e}"));
                }
            }
        }
        // NaN of either sign in x with y = 0, and x = 1 with NaN y
        assert_eq!(pow_1(-f64::NAN, 0.0), 1.0);
        assert_eq!(pow_1(1.0, -f64::NAN), 1.0);
        assert!(bad.is_empty(), "{}", bad.join("\n"));
    }

    #[test]
    fn exp_and_ln_special_cases_equal_glibc() {
        let mut xs = SPECIALS.to_vec();
        xs.extend([
            709.782712893384,
            709.7827128933841,
            -708.3964185322641,
            -708.4,
            -744.0,
            -745.1332191019411,
            -745.1332191019412,
            -746.0,
            710.0,
            -1e300,
            1e300,
            1e-300,
            1e-20,
            -1e-20,
        ]);
        let mut bad = Vec::new();
        for &x in &xs {
            for (name, g, w) in [("exp", exp_1(x), x.exp()), ("ln", ln_1(x), x.ln())] {
                let ok = if w.is_finite() && w != 0.0 && g.is_finite() {
                    ulps(g, w) <= 1
                } else {
                    same_class_and_value(g, w)
                };
                if !ok {
                    bad.push(format!("{name}({x:e}) = {g:e}, glibc {w:e}"));
                }
            }
        }
        assert!(bad.is_empty(), "{}", bad.join("\n"));
    }

    fn samples() -> usize {
        if cfg!(debug_assertions) {
            100_000
        } else {
            1_000_000
        }
    }

    /// Max ulp distance to glibc over `samples()` draws of `gen`.
    fn max_ulps(
        seed: u64,
        gen: impl Fn(&mut u64) -> (f64, f64),
        f: impl Fn(f64, f64) -> f64,
        g: impl Fn(f64, f64) -> f64,
    ) -> (u64, f64, f64, usize) {
        let mut s = seed;
        let (mut worst, mut wx, mut wy, mut over1) = (0, 0.0, 0.0, 0);
        for _ in 0..samples() {
            let (x, y) = gen(&mut s);
            let (a, b) = (f(x, y), g(x, y));
            assert_eq!(a.is_nan(), b.is_nan(), "{x:e} {y:e}: {a:e} vs {b:e}");
            let u = ulps(a, b);
            if u > 1 {
                over1 += 1;
            }
            if u > worst {
                (worst, wx, wy) = (u, x, y);
            }
        }
        (worst, wx, wy, over1)
    }

    #[test]
    fn random_accuracy_against_glibc() {
        let n = samples();
        // exp over its whole finite range, including gradual underflow
        let (e, ex, _, e1) = max_ulps(1, |s| (-745.0 + 1455.0 * rng(s), 0.0), |x, _| exp_1(x), |x, _| x.exp());
        let (es, esx, _, _) = max_ulps(2, |s| (-1.0 + 2.0 * rng(s), 0.0), |x, _| exp_1(x), |x, _| x.exp());
        // ln over every binade (log-uniform over the positive doubles, subnormals included)
        let (l, lx, _, l1) = max_ulps(
            3,
            |s| (f64::from_bits((rng(s) * 0x7fefffffffffffffu64 as f64) as u64), 0.0),
            |x, _| ln_1(x),
            |x, _| x.ln(),
        );
        let (ln1, ln1x, _, _) = max_ulps(4, |s| (0.5 + rng(s), 0.0), |x, _| ln_1(x), |x, _| x.ln());
        // pow: x log-uniform in [1e-300, 1e300], y such that |y ln x| ≤ 745 (every result
        // finite and non-zero or gradually underflowing: the hardest case for the exponent)
        let (p, px, py, p1) = max_ulps(
            5,
            |s| {
                let x = 10f64.powf(-300.0 + 600.0 * rng(s));
                let t = -745.0 + 1454.0 * rng(s);
                (x, t / x.ln())
            },
            pow_1,
            f64::powf,
        );
        // pow over the model's ranges: x in (0, 1e4], y in [-3, 3]
        let (pm, pmx, pmy, _) = max_ulps(6, |s| (1e4 * rng(s), -3.0 + 6.0 * rng(s)), pow_1, f64::powf);
        // negative x with integer y
        let (pn, pnx, pny, _) = max_ulps(7, |s| (-100.0 * rng(s), (-60.0 + 120.0 * rng(s)).round()), pow_1, f64::powf);
        eprintln!("vector kernels vs glibc, {n} samples each (max ulps; samples > 1 ulp):");
        eprintln!("  exp  x∈[-745,710]           {e} at {ex:e} ({e1})");
        eprintln!("  exp  x∈[-1,1]               {es} at {esx:e}");
        eprintln!("  ln   all positive doubles   {l} at {lx:e} ({l1})");
        eprintln!("  ln   x∈[0.5,1.5]            {ln1} at {ln1x:e}");
        eprintln!("  pow  |y ln x| ≤ 745         {p} at ({px:e}, {py:e}) ({p1})");
        eprintln!("  pow  x∈(0,1e4], y∈[-3,3]     {pm} at ({pmx:e}, {pmy:e})");
        eprintln!("  pow  x∈[-100,0), integer y  {pn} at ({pnx:e}, {pny:e})");
        assert!(e <= 2 && es <= 1 && l <= 1 && ln1 <= 1 && p <= 2 && pm <= 1 && pn <= 2);
    }

    #[test]
    fn widths_dispatch_and_positions_agree_bitwise() {
        let mut s = 11;
        let xs: Vec<f64> = (0..64).map(|i| if i % 9 == 0 { SPECIALS[i % 24] } else { 50.0 * rng(&mut s) }).collect();
        let ys: Vec<f64> = (0..64).map(|_| -4.0 + 8.0 * rng(&mut s)).collect();
        let x8: [f64; 8] = std::array::from_fn(|i| xs[i]);
        let y8: [f64; 8] = std::array::from_fn(|i| ys[i]);
        let (p8, e8, l8) = (pow(&x8, &y8), exp(&y8), ln(&x8));
        let portable = Isa::Portable;
        let (pp, ep, lp) = (
            by_isa::pow(portable, &x8, &y8).unwrap(),
            by_isa::exp(portable, &y8).unwrap(),
            by_isa::ln(portable, &x8).unwrap(),
        );
        // every compiled variant this CPU has (portable with software fma, AVX2 + FMA, AVX-512)
        for isa in [Isa::Portable, Isa::Avx2, Isa::Avx512] {
            if let (Some(p), Some(e), Some(l)) =
                (by_isa::pow(isa, &x8, &y8), by_isa::exp(isa, &y8), by_isa::ln(isa, &x8))
            {
                for i in 0..8 {
                    assert_eq!(p[i].to_bits(), p8[i].to_bits(), "pow {isa:?} lane {i}");
                    assert_eq!(e[i].to_bits(), e8[i].to_bits(), "exp {isa:?} lane {i}");
                    assert_eq!(l[i].to_bits(), l8[i].to_bits(), "ln {isa:?} lane {i}");
                }
            }
        }
        for i in 0..8 {
            let p4 = pow(&[x8[i], 1.0, 2.0, 3.0], &[y8[i], 0.5, 0.5, 0.5])[0];
            let p1 = pow(&[x8[i]], &[y8[i]])[0];
            for v in [p4, p1, pp[i], pow_1(x8[i], y8[i])] {
                assert_eq!(v.to_bits(), p8[i].to_bits(), "pow lane {i}");
            }
            assert_eq!(ep[i].to_bits(), e8[i].to_bits());
            assert_eq!(exp(&[y8[i]])[0].to_bits(), e8[i].to_bits());
            assert_eq!(lp[i].to_bits(), l8[i].to_bits());
            assert_eq!(ln(&[x8[i], 7.0, 7.0, 7.0])[0].to_bits(), l8[i].to_bits());
        }
    }
}
