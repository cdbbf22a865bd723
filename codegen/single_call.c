/*
 * CPython extension for the single-trajectory call Kernel.integrate (hand-written; not generated).
 *
 * A thin wrapper and nothing more: it converts the call's arguments, calls the kernel library's
 * own sf_integrate (codegen/dop853.c) through the function pointer the Python side hands over,
 * and builds the Trajectory. It computes no floating-point value itself, so its results are the
 * ctypes path's bit for bit (the same machine code of the same library does the arithmetic); the
 * kernel library stays plain C, usable without Python. What it saves is the Python and ctypes
 * work of the ctypes path (argument objects, a per-thread workspace, numpy calls), about 15 us
 * a call on the benchmark's machine, which for a short run is as much as the integration.
 *
 * It takes the common case only: y0, p and t_eval float64 ndarrays or lists/tuples of floats
 * of the right length (t_eval may be None), scalars float or small int, every value acceptable to
 * the ctypes path's checks. Anything else it declines (returns NotImplemented) and codegen/kernel.py runs the ctypes
 * path, which checks the input and raises its usual errors, or converts what numpy converts.
 *
 * Thread safety: no mutable state outside the call's stack (workspace and the lent step-record
 * buffers live there); the GIL is released around the integration, as ctypes does.
 * Built by codegen/build.py (build_extension) against this Python's headers and numpy's.
 */
#define PY_SSIZE_T_CLEAN
#include <Python.h>
#include <structmember.h>
#define NPY_NO_DEPRECATED_API NPY_1_7_API_VERSION
#include <numpy/arrayobject.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* sf_record of codegen/dop853.c (its layout is part of the library's C interface). */
typedef struct {
    double *t, *y;
    long n, cap;
    int external;
} sf_record;

typedef int (*sf_integrate_fn)(const double *p, double t0, const double *y0, double t_end,
                               double rtol, double atol, const double *opts,
                               const double *t_eval, long n_eval, double *y_eval, sf_record *rec,
                               double *out);
typedef void (*sf_record_take_fn)(sf_record *rec, double *out);

#define MAX_DIM 64
#define MAX_NPAR 256
#define NOPT 8             /* SF_NOPT of dop853.c; Kernel checks sf_nopt() at load */
#define NCNT 4             /* SF_NCNT */
#define RECORD_ROWS 512    /* as the ctypes path: a limit-cycle run takes ~100 accepted steps */
#define RECORD_Y 4096      /* doubles of lent state rows: 32 kB of stack, 512 rows at dim 8 */
#define SMALL_INT 9007199254740992LL   /* 2^53: ints beyond it are declined (rounding) */

typedef struct {
    PyObject_HEAD
    sf_integrate_fn integrate;
    sf_record_take_fn take;
    int dim, npar;
    PyObject *trajectory;  /* codegen.kernel.Trajectory (a dataclass with slots) */
    Py_ssize_t offset[9];  /* of its fields FIELD_NAMES in an instance */
    PyObject *keep;        /* the ctypes library object: keeps the functions loaded */
    PyObject *fallback;    /* Kernel.integrate bound to the kernel: the ctypes path */
    PyObject *failed;      /* Kernel._failed(res, y0, raise_on_error): raises for a status < 0 */
    PyObject *defaults;    /* the defaults of Kernel.integrate's parameters PARAMS (None where
                              there is none) */
} Binding;

/* Kernel.integrate's parameters, in its order; the first NPOS may be given by position, the
 * first NREQUIRED must be given. bind() checks them against the Python signature. */
#define NPARAMS 15
#define NPOS 6
#define NREQUIRED 3
enum {Y0, T_END, P, RTOL, ATOL, T_EVAL, T0, FIRST_STEP, MAX_STEP, MAX_STEPS, LC_TOL, LC_PERIODS,
      BLOWUP, DECAY, RAISE_ON_ERROR};
static const char *const PARAMS[NPARAMS] = {
    "y0", "t_end", "p", "rtol", "atol", "t_eval", "t0", "first_step", "max_step", "max_steps",
    "limit_cycle_tol", "limit_cycle_periods", "blowup", "decay", "raise_on_error"};
static PyObject *s_params[NPARAMS];

static PyObject *s_fields[9];
static const char *const FIELD_NAMES[9] = {"t", "y", "status", "t_final", "y_final", "nfev",
                                           "nstep", "naccept", "nreject"};

/* A scalar as the ctypes path reads it (float(x)), or 0 if declined: float (numpy float64 is
 * one) or an int of at most 2^53 in magnitude (converted exactly). */
static int scalar(PyObject *o, double *x)
{
    if (PyFloat_Check(o)) {
        *x = PyFloat_AS_DOUBLE(o);
        return 1;
    }
    if (PyLong_CheckExact(o)) {
        int overflow = 0;
        long long v = PyLong_AsLongLongAndOverflow(o, &overflow);
        if (overflow || v > SMALL_INT || v < -SMALL_INT) {
            PyErr_Clear();
            return 0;
        }
        *x = (double)v;
        return 1;
    }
    return 0;
}

/* An option as the ctypes path's options vector stores it (``x or 0.0``): None, and any zero
 * (-0.0 too), is +0.0. */
static int option(PyObject *o, double *x)
{
    if (o == Py_None) {
        *x = 0.0;
        return 1;
    }
    if (!scalar(o, x))
        return 0;
    if (*x == 0)
        *x = 0.0;
    return 1;
}

/* A vector of exactly n doubles: a native-order float64 ndarray of shape (n,) (any stride), or a
 * list/tuple of n floats/small ints. 0: declined. */
static int vector(PyObject *o, int n, double *out)
{
    if (PyArray_CheckExact(o)) {
        PyArrayObject *a = (PyArrayObject *)o;
        if (PyArray_TYPE(a) != NPY_DOUBLE || PyArray_NDIM(a) != 1 || PyArray_DIM(a, 0) != n
            || !PyArray_ISNOTSWAPPED(a))
            return 0;
        const char *d = PyArray_BYTES(a);
        npy_intp s = PyArray_STRIDE(a, 0);
        for (int i = 0; i < n; i++)
            memcpy(out + i, d + i * s, sizeof(double));
        return 1;
    }
    if (PyList_CheckExact(o) || PyTuple_CheckExact(o)) {
        if (PySequence_Fast_GET_SIZE(o) != n)
            return 0;
        PyObject **items = PySequence_Fast_ITEMS(o);
        for (int i = 0; i < n; i++)
            if (!scalar(items[i], out + i))
                return 0;
        return 1;
    }
    return 0;
}

/* The memory of a trajectory's arrays: one allocation that arrays view (their base). numpy's
 * own allocation (its memory-handler lookup) costs half again as much as a view of this, and a
 * result has three arrays: t and y share one block, y_final has its own, so that keeping
 * y_final does not keep the step record alive. */
typedef struct {
    PyObject_VAR_HEAD
    double data[];
} Block;

static PyTypeObject BlockType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "_sf_single_call.Block",
    .tp_basicsize = sizeof(Block),
    .tp_itemsize = sizeof(double),
    .tp_flags = Py_TPFLAGS_DEFAULT,
    .tp_doc = "memory of the arrays of a trajectory (their base)",
};

static Block *new_block(Py_ssize_t n)
{
    return PyObject_NewVar(Block, &BlockType, n);
}

/* A C-contiguous float64 array of shape dims[:nd] viewing block's data from offset on; steals
 * the reference to block. */
static PyObject *view(Block *block, Py_ssize_t offset, int nd, npy_intp *dims)
{
    PyObject *a = PyArray_NewFromDescr(&PyArray_Type, PyArray_DescrFromType(NPY_DOUBLE), nd, dims,
                                       NULL, block->data + offset, NPY_ARRAY_CARRAY, NULL);
    if (!a || PyArray_SetBaseObject((PyArrayObject *)a, (PyObject *)block) < 0) {
        Py_XDECREF(a);
        if (a == NULL)
            Py_DECREF(block);
        return NULL;
    }
    return a;
}

/* The arguments a (in PARAMS order) of sf_integrate as the ctypes path makes them, but t_eval;
 * 0 if declined (input left to the ctypes path). x: t_end, rtol, atol, t0. */
static int parse(Binding *self, PyObject *const *a, double *y, double *p, double *x,
                 double *opts)
{
    double lc_tol;
    memset(opts, 0, sizeof(double) * NOPT);
    if (!vector(a[Y0], self->dim, y) || !vector(a[P], self->npar, p)
        || !scalar(a[T_END], x + 0) || !scalar(a[RTOL], x + 1) || !scalar(a[ATOL], x + 2)
        || !scalar(a[T0], x + 3) || !option(a[FIRST_STEP], opts + 0)
        || !option(a[MAX_STEP], opts + 1) || !option(a[MAX_STEPS], opts + 2)
        || !option(a[LC_TOL], &lc_tol) || !scalar(a[LC_PERIODS], opts + 4)
        || !option(a[BLOWUP], opts + 5) || !option(a[DECAY], opts + 6))
        return 0;
    /* the ctypes path's input checks; it raises for these, so they are its to report */
    if (!(isfinite(x[1]) && x[1] > 0) || !(isfinite(x[2]) && x[2] >= 0)
        || !(x[0] >= x[3] && x[0] < INFINITY) || (a[LC_TOL] != Py_None && !(lc_tol > 0)))
        return 0;
    opts[3] = lc_tol;
    return 1;
}

/* t_eval as the ctypes path takes it (np.ascontiguousarray(np.atleast_1d(t_eval), float64), then
 * sorted and inside [t0, t_end]): a C-contiguous native float64 ndarray of one dimension is used
 * in place and returned as t, as ascontiguousarray returns it; a list or tuple of floats/small
 * ints is copied into a new array *t_arr. 0: declined (other types, NaN, a failed check). */
static int times(PyObject *o, double t0, double t_end, const double **te, npy_intp *n,
                 PyObject **t_arr)
{
    if (PyArray_CheckExact(o)) {
        PyArrayObject *a = (PyArrayObject *)o;
        if (PyArray_TYPE(a) != NPY_DOUBLE || PyArray_NDIM(a) != 1 || !PyArray_ISCARRAY_RO(a)
            || !PyArray_ISNOTSWAPPED(a))
            return 0;
        *te = PyArray_DATA(a);
        *n = PyArray_DIM(a, 0);
        Py_INCREF(o);
        *t_arr = o;
    } else if (PyList_CheckExact(o) || PyTuple_CheckExact(o)) {
        *n = PySequence_Fast_GET_SIZE(o);
        Block *b = new_block(*n);
        if (!b)
            return -1;
        PyObject **items = PySequence_Fast_ITEMS(o);
        for (npy_intp i = 0; i < *n; i++)
            if (!scalar(items[i], b->data + i)) {
                Py_DECREF(b);
                return 0;
            }
        *te = b->data;
        npy_intp dims[1] = {*n};
        if (!(*t_arr = view(b, 0, 1, dims)))
            return -1;
    } else {
        return 0;
    }
    const double *t = *te;
    for (npy_intp i = 0; i < *n; i++)
        if (isnan(t[i]) || (i > 0 && t[i] < t[i - 1]))
            goto decline;
    if (*n && (t[0] < t0 || t[*n - 1] > t_end))
        goto decline;
    return 1;
decline:
    Py_CLEAR(*t_arr);
    return 0;
}

/* The step record as the arrays t (n,) and y (n, dim) sharing one block. */
static int record_arrays(Binding *self, sf_record *rec, const double *rec_t, const double *rec_y,
                         PyObject **t_arr, PyObject **y_arr)
{
    const int dim = self->dim;
    const npy_intp n = rec->n;
    npy_intp tdims[1] = {n}, ydims[2] = {n, dim};
    Block *record = new_block(n * (dim + 1) + 1);
    if (!record)
        return -1;
    if (rec->external) {
        memcpy(record->data, rec_t, sizeof(double) * n);
        memcpy(record->data + n, rec_y, sizeof(double) * n * dim);
    } else {
        /* the record moved to the library's memory: fetch it (and free it there) */
        double *buf = PyMem_Malloc(sizeof(double) * (size_t)(n * (dim + 1) + 1));
        if (!buf) {
            Py_DECREF(record);
            PyErr_NoMemory();
            return -1;
        }
        self->take(rec, buf);
        for (npy_intp k = 0; k < n; k++) {
            record->data[k] = buf[k * (dim + 1)];
            memcpy(record->data + n + k * dim, buf + k * (dim + 1) + 1, sizeof(double) * dim);
        }
        PyMem_Free(buf);
    }
    Py_INCREF(record);
    *t_arr = view(record, 0, 1, tdims);
    *y_arr = view(record, n, 2, ydims);
    return *t_arr && *y_arr ? 0 : -1;
}

/* The run of Kernel.integrate for the arguments a (in PARAMS order): a Trajectory (whatever its
 * status), or NotImplemented if declined (input left to the ctypes path). */
static PyObject *run(Binding *self, PyObject *const *a)
{
    const int dim = self->dim;
    double y[MAX_DIM], p[MAX_NPAR], opts[NOPT], out[MAX_DIM + 2 + NCNT], x[4];
    if (!parse(self, a, y, p, x, opts))
        Py_RETURN_NOTIMPLEMENTED;
    const double t_end = x[0], rtol = x[1], atol = x[2], t0 = x[3];
    npy_intp fdims[1] = {dim};
    PyObject *t_arr = NULL, *y_arr = NULL, *f_arr = NULL;
    int st;
    if (a[T_EVAL] == Py_None) {
        /* the step record in buffers lent from this stack frame, as the ctypes path lends its
         * per-thread ones; a longer run moves to memory of the library's own */
        const long rows = RECORD_Y / dim < RECORD_ROWS ? RECORD_Y / dim : RECORD_ROWS;
        double rec_t[RECORD_ROWS], rec_y[RECORD_Y];
        sf_record rec = {rec_t, rec_y, 0, rows, 1};
        Py_BEGIN_ALLOW_THREADS
        st = self->integrate(p, t0, y, t_end, rtol, atol, opts, NULL, 0, NULL, &rec, out);
        Py_END_ALLOW_THREADS
        if (record_arrays(self, &rec, rec_t, rec_y, &t_arr, &y_arr) < 0)
            st = 0;     /* the error is set: t_arr or y_arr is NULL, nothing is returned */
    } else {
        const double *te = NULL;
        npy_intp n = 0;
        int ok = times(a[T_EVAL], t0, t_end, &te, &n, &t_arr);
        if (ok <= 0) {
            if (ok < 0)
                return NULL;
            Py_RETURN_NOTIMPLEMENTED;
        }
        /* y at t_eval, NaN where the run does not reach (np.full((n, dim), nan) there) */
        Block *ye = new_block(n * dim);
        if (!ye) {
            Py_DECREF(t_arr);
            return NULL;
        }
        for (npy_intp i = 0; i < n * dim; i++)
            ye->data[i] = NAN;
        Py_BEGIN_ALLOW_THREADS
        st = self->integrate(p, t0, y, t_end, rtol, atol, opts, te, (long)n, ye->data, NULL, out);
        Py_END_ALLOW_THREADS
        npy_intp ydims[2] = {n, dim};
        y_arr = view(ye, 0, 2, ydims);
    }
    Block *final = new_block(dim);
    if (final) {
        memcpy(final->data, out, sizeof(double) * dim);
        f_arr = view(final, 0, 1, fdims);
    }
    PyObject *vals[9] = {t_arr, y_arr, PyLong_FromLong(st), PyFloat_FromDouble(out[dim]),
                         f_arr,
                         PyLong_FromLong((long)out[dim + 1]), PyLong_FromLong((long)out[dim + 2]),
                         PyLong_FromLong((long)out[dim + 3]), PyLong_FromLong((long)out[dim + 4])};
    PyObject *res = NULL;
    for (int i = 0; i < 9; i++)
        if (!vals[i])
            goto finish;
    /* the instance as Trajectory(...) makes it (object.__new__, then __init__, which only
     * assigns the fields), its slots filled directly: calling __init__ or setting the nine
     * attributes costs about 0.3 us, a third of the budget */
    res = ((PyTypeObject *)self->trajectory)->tp_alloc((PyTypeObject *)self->trajectory, 0);
    if (!res)
        goto finish;
    for (int i = 0; i < 9; i++) {
        *(PyObject **)((char *)res + self->offset[i]) = vals[i];   /* the reference moves */
        vals[i] = NULL;
    }
finish:
    for (int i = 0; i < 9; i++)
        Py_XDECREF(vals[i]);
    return res;
}

/* Binding.integrate: Kernel.integrate's signature and results. The arguments are sorted into
 * PARAMS order by hand (a fraction of what argument-parsing helpers cost); a call the fast path
 * does not take (unknown or repeated keywords, too many positional arguments, declined input)
 * goes to the ctypes path as it was made, which raises or runs it. */
static PyObject *binding_call(Binding *self, PyObject *const *args, Py_ssize_t nargs,
                              PyObject *kwnames)
{
    PyObject *a[NPARAMS];
    Py_ssize_t nkw = kwnames ? PyTuple_GET_SIZE(kwnames) : 0;
    unsigned given = 0;
    if (nargs > NPOS)
        goto slow;
    for (Py_ssize_t i = 0; i < nargs; i++) {
        a[i] = args[i];
        given |= 1u << i;
    }
    for (Py_ssize_t j = 0; j < nkw; j++) {
        PyObject *key = PyTuple_GET_ITEM(kwnames, j);
        int i = 0;
        while (i < NPARAMS && key != s_params[i])   /* keywords are interned, as are s_params */
            i++;
        if (i == NPARAMS)
            for (i = 0; i < NPARAMS; i++)
                if (PyUnicode_CompareWithASCIIString(key, PARAMS[i]) == 0)
                    break;
        if (i == NPARAMS || (given & (1u << i)))
            goto slow;
        a[i] = args[nargs + j];
        given |= 1u << i;
    }
    if ((given & ((1u << NREQUIRED) - 1)) != (1u << NREQUIRED) - 1)
        goto slow;
    for (int i = NREQUIRED; i < NPARAMS; i++)
        if (!(given & (1u << i)))
            a[i] = PyTuple_GET_ITEM(self->defaults, i);
    PyObject *res = run(self, a);
    if (res == Py_NotImplemented) {
        Py_DECREF(res);
        goto slow;
    }
    if (res && *(PyObject **)((char *)res + self->offset[2]) != NULL
        && PyLong_AsLong(*(PyObject **)((char *)res + self->offset[2])) < 0) {
        PyObject *r = PyObject_CallFunctionObjArgs(self->failed, res, a[Y0], a[RAISE_ON_ERROR],
                                                   NULL);
        if (!r)
            Py_CLEAR(res);
        Py_XDECREF(r);
    }
    return res;
slow:
    return PyObject_Vectorcall(self->fallback, args, nargs, kwnames);
}

/* Binding.repeat(n, y0, t_end, p, rtol, atol): the run of integrate(y0, t_end, p, rtol, atol)
 * n times in a C loop, step record included, no result made: what the library's single-run code
 * costs without any Python between the calls (bench/kernel.py splits the call's overhead so). */
static PyObject *binding_repeat(Binding *self, PyObject *const *args, Py_ssize_t nargs)
{
    PyObject *a[NPARAMS];
    long n = nargs == 6 ? PyLong_AsLong(args[0]) : -1;
    if (n < 0) {
        if (!PyErr_Occurred())
            PyErr_SetString(PyExc_TypeError, "repeat(n >= 0, y0, t_end, p, rtol, atol)");
        return NULL;
    }
    for (int i = 0; i < NPARAMS; i++)
        a[i] = i <= ATOL ? args[i + 1] : PyTuple_GET_ITEM(self->defaults, i);
    double y[MAX_DIM], p[MAX_NPAR], opts[NOPT], out[MAX_DIM + 2 + NCNT], x[4];
    if (!parse(self, a, y, p, x, opts)) {
        PyErr_SetString(PyExc_ValueError, "repeat(): input the fast path declines");
        return NULL;
    }
    const long rows = RECORD_Y / self->dim < RECORD_ROWS ? RECORD_Y / self->dim : RECORD_ROWS;
    double rec_t[RECORD_ROWS], rec_y[RECORD_Y];
    int st = 0;
    Py_BEGIN_ALLOW_THREADS
    for (long k = 0; k < n; k++) {
        sf_record rec = {rec_t, rec_y, 0, rows, 1};
        st = self->integrate(p, x[3], y, x[0], x[1], x[2], opts, NULL, 0, NULL, &rec, out);
        if (!rec.external) {
            free(rec.t);    /* the library's malloc'd record (same C library) */
            free(rec.y);
        }
    }
    Py_END_ALLOW_THREADS
    return PyLong_FromLong(st);
}

static int binding_traverse(Binding *self, visitproc visit, void *arg)
{
    Py_VISIT(self->trajectory);
    Py_VISIT(self->keep);
    Py_VISIT(self->fallback);
    Py_VISIT(self->failed);
    Py_VISIT(self->defaults);
    return 0;
}

static int binding_clear(Binding *self)
{
    Py_CLEAR(self->trajectory);
    Py_CLEAR(self->keep);
    Py_CLEAR(self->fallback);
    Py_CLEAR(self->failed);
    Py_CLEAR(self->defaults);
    return 0;
}

static void binding_dealloc(Binding *self)
{
    PyObject_GC_UnTrack(self);
    binding_clear(self);
    PyObject_GC_Del(self);
}

static PyMethodDef binding_methods[] = {
    {"integrate", (PyCFunction)(void (*)(void))binding_call, METH_FASTCALL | METH_KEYWORDS,
     "integrate($self, /, y0, t_end, p, rtol=1e-09, atol=1e-12, t_eval=None, *, t0=0.0, "
     "first_step=None, max_step=None, max_steps=None, limit_cycle_tol=None, "
     "limit_cycle_periods=1.0, blowup=10000.0, decay=None, raise_on_error=True)\n--\n\n"
     "Kernel.integrate through the single-call extension (codegen/single_call.c): the same "
     "arguments, results and errors."},
    {"repeat", (PyCFunction)(void (*)(void))binding_repeat, METH_FASTCALL,
     "repeat(n, y0, t_end, p, rtol, atol): that run n times in a C loop, no result (timing)"},
    {NULL, NULL, 0, NULL}};

static PyTypeObject BindingType = {
    PyVarObject_HEAD_INIT(NULL, 0).tp_name = "_sf_single_call.Binding",
    .tp_basicsize = sizeof(Binding),
    .tp_dealloc = (destructor)binding_dealloc,
    .tp_flags = Py_TPFLAGS_DEFAULT | Py_TPFLAGS_HAVE_GC,
    .tp_doc = "sf_integrate of one kernel library, bound for single calls",
    .tp_traverse = (traverseproc)binding_traverse,
    .tp_clear = (inquiry)binding_clear,
    .tp_methods = binding_methods,
};

/* bind(integrate_address, record_take_address, dim, npar, trajectory_class, keep, fallback,
 *      failed, names, defaults): names and defaults of Kernel.integrate's parameters (None for a
 *      required one), checked against PARAMS */
static PyObject *bind(PyObject *module, PyObject *const *args, Py_ssize_t nargs)
{
    if (nargs != 10) {
        PyErr_SetString(PyExc_TypeError, "bind() takes 10 arguments");
        return NULL;
    }
    if (!PyTuple_Check(args[8]) || !PyTuple_Check(args[9]) || PyTuple_GET_SIZE(args[8]) != NPARAMS
        || PyTuple_GET_SIZE(args[9]) != NPARAMS) {
        PyErr_Format(PyExc_TypeError, "bind(): names and defaults must be tuples of %d",
                     NPARAMS);
        return NULL;
    }
    for (int i = 0; i < NPARAMS; i++) {
        PyObject *nm = PyTuple_GET_ITEM(args[8], i);
        if (!PyUnicode_Check(nm) || PyUnicode_CompareWithASCIIString(nm, PARAMS[i]) != 0) {
            PyErr_Format(PyExc_TypeError, "bind(): parameter %d of Kernel.integrate is not %s",
                         i, PARAMS[i]);
            return NULL;
        }
    }
    void *f = PyLong_AsVoidPtr(args[0]), *g = PyLong_AsVoidPtr(args[1]);
    long dim = PyLong_AsLong(args[2]), npar = PyLong_AsLong(args[3]);
    if (PyErr_Occurred())
        return NULL;
    if (!f || !g || dim < 1 || dim > MAX_DIM || npar < 0 || npar > MAX_NPAR
        || !PyType_Check(args[4])) {
        PyErr_Format(PyExc_ValueError, "bind(): need two function addresses, 1 <= dim <= %d, "
                     "0 <= npar <= %d and a class", MAX_DIM, MAX_NPAR);
        return NULL;
    }
    /* the slot of each field: a writable object member of the class, as dataclass(slots=True)
     * makes them */
    Py_ssize_t offset[9];
    for (int i = 0; i < 9; i++) {
        PyObject *d = PyObject_GetAttr(args[4], s_fields[i]);
        if (!d)
            return NULL;
        int ok = Py_IS_TYPE(d, &PyMemberDescr_Type)
                 && ((PyMemberDescrObject *)d)->d_member->type == T_OBJECT_EX
                 && !(((PyMemberDescrObject *)d)->d_member->flags & READONLY);
        if (ok)
            offset[i] = ((PyMemberDescrObject *)d)->d_member->offset;
        Py_DECREF(d);
        if (!ok) {
            PyErr_Format(PyExc_TypeError, "bind(): field %s of the trajectory class is not a "
                         "slot", FIELD_NAMES[i]);
            return NULL;
        }
    }
    Binding *b = PyObject_GC_New(Binding, &BindingType);
    if (!b)
        return NULL;
    memcpy(b->offset, offset, sizeof offset);
    b->integrate = (sf_integrate_fn)f;
    b->take = (sf_record_take_fn)g;
    b->dim = (int)dim;
    b->npar = (int)npar;
    Py_INCREF(args[4]);
    b->trajectory = args[4];
    Py_INCREF(args[5]);
    b->keep = args[5];
    Py_INCREF(args[6]);
    b->fallback = args[6];
    Py_INCREF(args[7]);
    b->failed = args[7];
    Py_INCREF(args[9]);
    b->defaults = args[9];
    PyObject_GC_Track(b);
    return (PyObject *)b;
}

static PyMethodDef module_methods[] = {
    {"bind", (PyCFunction)(void (*)(void))bind, METH_FASTCALL,
     "bind(integrate_address, record_take_address, dim, npar, trajectory_class, keep, "
     "fallback, failed, names, defaults)"},
    {NULL, NULL, 0, NULL}};

static struct PyModuleDef module_def = {PyModuleDef_HEAD_INIT, "_sf_single_call",
                                        "Single-trajectory calls of a kernel library", -1,
                                        module_methods};

PyMODINIT_FUNC PyInit__sf_single_call(void)
{
    import_array();
    if (PyType_Ready(&BindingType) < 0 || PyType_Ready(&BlockType) < 0)
        return NULL;
    for (int i = 0; i < 9; i++)
        if (!(s_fields[i] = PyUnicode_InternFromString(FIELD_NAMES[i])))
            return NULL;
    for (int i = 0; i < NPARAMS; i++)
        if (!(s_params[i] = PyUnicode_InternFromString(PARAMS[i])))
            return NULL;
    PyObject *m = PyModule_Create(&module_def);
    if (m && PyModule_AddIntConstant(m, "NOPT", NOPT) < 0) {
        Py_DECREF(m);
        return NULL;
    }
    return m;
}
